-- Drives Neovim's built-in LSP client against `vib lsp` (tests/cli/nvim.rs):
-- opens a model with an error (offering UTF-8 when $VIB_ENCODING says so), waits for its diagnostics, asks two hovers,
-- formats a second buffer, and writes what it saw as JSON to $VIB_OUT.
-- Every wait is bounded; any failure is written out as `error`.
local out = {}
local function finish()
  local file = io.open(os.getenv('VIB_OUT'), 'w')
  file:write(vim.fn.json_encode(out))
  file:close()
  vim.cmd('qa!')
end

local function hover(buf, id, line, character)
  local params = {
    textDocument = { uri = vim.uri_from_bufnr(buf) },
    position = { line = line, character = character },
  }
  local answers = vim.lsp.buf_request_sync(buf, 'textDocument/hover', params, 5000) or {}
  local answer = answers[id] or {}
  local result = answer.result or {}
  return (result.contents or {}).value or vim.inspect(answer)
end

local ok, err = pcall(function()
  vim.cmd('edit ' .. vim.fn.fnameescape(os.getenv('VIB_EXAMPLE')))
  local buf = vim.api.nvim_get_current_buf()
  local config = {
    name = 'vib',
    cmd = { os.getenv('VIB_BIN'), 'lsp' },
    root_dir = vim.fn.getcwd(),
  }
  if os.getenv('VIB_ENCODING') == 'utf-8' then
    -- Offer UTF-8: clangd's offsetEncoding (Neovim 0.7), positionEncodings (LSP 3.17).
    local capabilities = vim.lsp.protocol.make_client_capabilities()
    capabilities.offsetEncoding = { 'utf-8' }
    capabilities.general = capabilities.general or {}
    capabilities.general.positionEncodings = { 'utf-8' }
    config.capabilities = capabilities
    config.offset_encoding = 'utf-8'
  end
  local id = vim.lsp.start_client(config)
  assert(id, 'the client did not start')
  vim.lsp.buf_attach_client(buf, id)
  vim.wait(10000, function() return #vim.diagnostic.get(buf) > 0 end, 20)
  out.diagnostics = {}
  for _, d in ipairs(vim.diagnostic.get(buf)) do
    local lsp = (d.user_data or {}).lsp or {}
    table.insert(out.diagnostics, {
      lnum = d.lnum, col = d.col, end_col = d.end_col, message = d.message,
      severity = d.severity, code = d.code or lsp.code,
    })
  end
  out.offset_encoding = vim.lsp.get_client_by_id(id).offset_encoding
  out.hover_coordinate = hover(buf, id, 4, 6)
  out.hover_parameter = hover(buf, id, 5, 12)

  vim.cmd('edit ' .. vim.fn.fnameescape(os.getenv('VIB_UNFORMATTED')))
  local second = vim.api.nvim_get_current_buf()
  vim.lsp.buf_attach_client(second, id)
  -- didOpen goes out on attaching, before the formatting request.
  vim.wait(5000, function() return vim.lsp.buf_is_attached(second, id) end, 20)
  if vim.lsp.buf.format then
    vim.lsp.buf.format({ timeout_ms = 5000, bufnr = second })
  else
    vim.lsp.buf.formatting_sync(nil, 5000)
  end
  out.formatted = table.concat(vim.api.nvim_buf_get_lines(second, 0, -1, false), '\n') .. '\n'
  vim.lsp.stop_client(id)
end)
if not ok then out.error = tostring(err) end
finish()
