//! README.md shows every command with its real output: this test runs each
//! `$ vib …` line of the README's fenced blocks with the built binary and
//! compares what it prints with the lines shown under it.
//!
//! What is read as what:
//! - a fenced block is checked when its first line starts with `$ vib`; every
//!   line of it that starts with `$ ` is a command (a line ending in `\`
//!   continues on the next), run by `sh` so that `;`, `&&`, quotes and
//!   `echo "status $?"` work as shown, the commands of one block in order in
//!   one directory;
//! - the lines up to the next command are its output: stdout alone, or, when
//!   that does not match, stdout and stderr interleaved as a terminal shows
//!   them (the command is run a second time with `2>&1`);
//! - a line that is `...` or `…` (indentation allowed) stands for any run of
//!   lines, none included, so abbreviated outputs stay abbreviated; every
//!   other line must be equal, trailing spaces aside.
//!
//! The commands run from a scratch directory holding a copy of `examples/`,
//! of the `docs/` files they name (so a `--plot docs/x.svg` never overwrites
//! the repository's) and of the files the README asks the reader to write.
//! A difference fails the test with the README's line and a diff of the
//! shown output against the printed one (abbreviated where the README is).

use crate::common::{code_cache_dir, scratch_file, vib};
use crate::student2::DRIVEN_IN_HZ;
use similar::TextDiff;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::time::Duration;

/// The files the README's commands read that the reader writes from its
/// prose, with no block showing their text; each gives exactly the message
/// the README shows for the command named in its comment.
const WRITTEN_BY_THE_READER: &[(&str, &str)] = &[
    // `vib check unit.vib`: a unit in an expression, the error at 6:13.
    (
        "unit.vib",
        "param m = 1 kg\nparam k = 100 N/m\ncoord x m\nkinetic 1/2*m*x'^2\n\
         potential 1/2*k*x^2\nforce x = 3 N\n",
    ),
    // `vib check driven_hz.vib`: a frequency in Hz inside cos, the warning at 8:18.
    ("driven_hz.vib", DRIVEN_IN_HZ),
    // `vib frf --param W=5:8:1 driven_hoop.vib`: the bead on the turning hoop
    // (examples/constraints/bead_on_hoop.vib) with a damper on x and the force
    // F cos(W t), at W = 6 rad/s (its rest at x = -0.41922, z = -0.2725), as
    // tests/library/constraints_follow.rs writes it.
    (
        "driven_hoop.vib",
        "param m = 0.1 kg\nparam g = 9.81 m/s^2\nparam R = 0.5 m\nparam W = 6 rad/s\n\
         param c = 0.05 N*s/m\nparam F = 0.2 N\ncoord x m in [-1, 1]\ncoord z m in [-1, 1]\n\
         kinetic 1/2*m*(x'^2 + z'^2) + 1/2*m*W^2*x^2\npotential m*g*z\n\
         dissipation 1/2*c*x'^2\nforce x = F*cos(W*t)\nconstraint hoop: x^2 + z^2 = R^2\n",
    ),
    // `vib identify bad.csv`: text where a number belongs, on line 3.
    ("bad.csv", "t,x\n0,1\n0.1,abc\n0.2,3\n"),
    // `vib identify backwards.csv`: time going back on line 4.
    ("backwards.csv", "t,x\n0,1\n0.1,2\n0.05,3\n"),
];

/// Files whose text is a fenced block of the README, named by that block's
/// first line: (file, first line).
const SHOWN_IN_THE_README: &[(&str, &str)] =
    &[("hurry.vib", "# A spring and bolt, written in a hurry.")];

/// Commands not run, by their text after `$ `, each with the reason. Only a
/// command that cannot run deterministically or cheaply belongs here (the
/// 10⁶-sample and shard commands are in blocks that do not start with
/// `$ vib`, so they are not read at all); every other command runs, and the
/// whole test takes about 9 s in the dev profile on two cores at load 5.
const SKIPPED: &[(&str, &str)] = &[];

/// How long one command may take before the test calls it hung.
const COMMAND_TIMEOUT: Duration = Duration::from_secs(120);

/// One `$ ` line of a block and the output the README shows under it.
struct ShownCommand {
    /// The README's line number of the `$ ` line (1-based).
    line: usize,
    /// The command after `$ `, continuation lines joined.
    text: String,
    /// The lines shown under it, up to the next command or the block's end.
    output: Vec<String>,
}

/// The checked blocks of `readme`, each its commands in order.
fn command_blocks(readme: &str) -> Vec<Vec<ShownCommand>> {
    fenced_blocks(readme)
        .into_iter()
        .filter(|(_, lines)| lines.first().is_some_and(|l| l.starts_with("$ vib")))
        .map(|(first, lines)| commands_of(first, &lines))
        .collect()
}

/// Every fenced block of `readme`: the line number of its first inner line
/// and its inner lines.
fn fenced_blocks(readme: &str) -> Vec<(usize, Vec<&str>)> {
    let mut blocks = Vec::new();
    let mut open: Option<(usize, Vec<&str>)> = None;
    for (index, line) in readme.lines().enumerate() {
        if line.trim_start().starts_with("```") {
            match open.take() {
                Some(block) => blocks.push(block),
                None => open = Some((index + 2, Vec::new())),
            }
        } else if let Some((_, lines)) = open.as_mut() {
            lines.push(line);
        }
    }
    blocks
}

/// The commands of one block whose first inner line is README line `first`.
fn commands_of(first: usize, lines: &[&str]) -> Vec<ShownCommand> {
    let mut commands: Vec<ShownCommand> = Vec::new();
    let mut rest = lines.iter().enumerate();
    while let Some((offset, line)) = rest.next() {
        match (line.strip_prefix("$ "), commands.last_mut()) {
            (Some(command), _) => {
                let mut text = command.to_string();
                while let Some(head) = text.strip_suffix('\\') {
                    let next = rest.next().map_or("", |(_, l)| l.trim());
                    text = format!("{} {next}", head.trim_end());
                }
                commands.push(ShownCommand {
                    line: first + offset,
                    text,
                    output: Vec::new(),
                });
            }
            (None, Some(command)) => command.output.push(line.to_string()),
            // A block starting with `$ vib` has a command before any output.
            (None, None) => {}
        }
    }
    commands
}

/// A line that stands for any run of printed lines.
fn is_ellipsis(line: &str) -> bool {
    matches!(line.trim(), "..." | "…")
}

fn same_line(shown: &str, printed: &str) -> bool {
    shown.trim_end() == printed.trim_end()
}

/// Does `shown`, with its ellipsis lines, match `printed` exactly?
fn shows(shown: &[String], printed: &[&str]) -> bool {
    // reach[j]: the shown lines so far match printed[..j] exactly.
    let mut reach = vec![false; printed.len() + 1];
    reach[0] = true;
    for line in shown {
        if is_ellipsis(line) {
            let mut reached = false;
            for cell in reach.iter_mut() {
                reached |= *cell;
                *cell = reached;
            }
        } else {
            for j in (0..printed.len()).rev() {
                reach[j + 1] = reach[j] && same_line(line, printed[j]);
            }
            reach[0] = false;
        }
    }
    reach[printed.len()]
}

/// `printed` with the runs the README's ellipses stand for folded back into
/// an ellipsis, so that a diff against `shown` shows only what differs.
fn abbreviated(shown: &[String], printed: &[&str]) -> Vec<String> {
    let mut folded = Vec::new();
    let mut next = 0;
    for (index, line) in shown.iter().enumerate() {
        let rest = &printed[next..];
        if is_ellipsis(line) {
            // Up to the next shown line that the rest prints, else nothing.
            let anchor = shown[index + 1..].iter().find(|l| !is_ellipsis(l));
            next += match anchor {
                None => rest.len(),
                Some(anchor) => rest.iter().position(|p| same_line(anchor, p)).unwrap_or(0),
            };
            folded.push(line.clone());
        } else if let Some(at) = rest.iter().position(|p| same_line(line, p)) {
            folded.extend(rest[..=at].iter().map(|p| p.to_string()));
            next += at + 1;
        }
    }
    folded.extend(printed[next..].iter().map(|p| p.to_string()));
    folded
}

/// The scratch directory the commands run in, prepared from the repository
/// and the README.
fn prepare_directory(readme: &str, blocks: &[Vec<ShownCommand>]) -> PathBuf {
    let blocks_text = fenced_blocks(readme);
    let mut files: Vec<(&str, String)> = WRITTEN_BY_THE_READER
        .iter()
        .map(|(name, text)| (*name, text.to_string()))
        .collect();
    for (name, first_line) in SHOWN_IN_THE_README {
        let (_, lines) = blocks_text
            .iter()
            .find(|(_, lines)| lines.first() == Some(first_line))
            .unwrap_or_else(|| panic!("README.md has no block starting `{first_line}` ({name})"));
        files.push((name, format!("{}\n", lines.join("\n"))));
    }
    let mut directory = None;
    for (name, text) in &files {
        let path = scratch_file("readme", name, text);
        directory = path.parent().map(Path::to_path_buf);
    }
    let directory = directory.unwrap_or_else(|| panic!("no scratch directory"));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    copy_tree(&root.join("examples"), &directory.join("examples"));
    let docs = directory.join("docs");
    std::fs::create_dir_all(&docs).unwrap_or_else(|e| panic!("cannot create {docs:?}: {e}"));
    let named_docs = blocks
        .iter()
        .flatten()
        .flat_map(|command| command.text.split_whitespace())
        .filter(|word| word.starts_with("docs/"));
    for word in named_docs {
        let source = root.join(word);
        if source.is_file() {
            copy_file(&source, &directory.join(word));
        }
    }
    directory
}

fn copy_file(from: &Path, to: &Path) {
    std::fs::copy(from, to).unwrap_or_else(|e| panic!("cannot copy {from:?} to {to:?}: {e}"));
}

/// Copies the folder `from` with everything below it to `to`.
fn copy_tree(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap_or_else(|e| panic!("cannot create {to:?}: {e}"));
    let entries = std::fs::read_dir(from).unwrap_or_else(|e| panic!("cannot list {from:?}: {e}"));
    for entry in entries {
        let path = entry
            .unwrap_or_else(|e| panic!("cannot list {from:?}: {e}"))
            .path();
        let Some(name) = path.file_name() else {
            continue;
        };
        if path.is_dir() {
            copy_tree(&path, &to.join(name));
        } else {
            copy_file(&path, &to.join(name));
        }
    }
}

/// Where the commands run: the scratch directory and a `PATH` that starts
/// with this build's `vib` (its code cache the tests' own, as `common::vib`'s).
struct Shell {
    directory: PathBuf,
    path: String,
}

impl Shell {
    fn new(directory: PathBuf) -> Shell {
        let binary = PathBuf::from(vib().get_program());
        let binary_dir = binary
            .parent()
            .unwrap_or_else(|| panic!("the vib binary {binary:?} has no folder"));
        let inherited = std::env::var("PATH").unwrap_or_default();
        let path = format!("{}:{inherited}", binary_dir.display());
        Shell { directory, path }
    }

    /// The stdout of `command`, with stderr interleaved when `with_stderr`.
    fn run(&self, command: &str, with_stderr: bool) -> String {
        let script = if with_stderr {
            format!("exec 2>&1\n{command}")
        } else {
            command.to_string()
        };
        let output = assert_cmd::Command::new("sh")
            .arg("-c")
            .arg(script)
            .current_dir(&self.directory)
            .env("PATH", &self.path)
            .env("VIB_CACHE_DIR", code_cache_dir())
            .timeout(COMMAND_TIMEOUT)
            .output()
            .unwrap_or_else(|e| panic!("sh did not run `{command}`: {e}"));
        String::from_utf8_lossy(&output.stdout).into_owned()
    }

    /// Runs `command`; `None` if it prints what the README shows, else the
    /// failure's message.
    fn check(&self, command: &ShownCommand) -> Option<String> {
        let stdout = self.run(&command.text, false);
        if shows(&command.output, &stdout.lines().collect::<Vec<_>>()) {
            return None;
        }
        let both = self.run(&command.text, true);
        let both_lines: Vec<&str> = both.lines().collect();
        if shows(&command.output, &both_lines) {
            return None;
        }
        // The diff against whichever of the two is nearer the README.
        let diffs = [stdout.lines().collect::<Vec<_>>(), both_lines].map(|printed| {
            let folded = abbreviated(&command.output, &printed);
            let shown: String = command.output.iter().map(|l| format!("{l}\n")).collect();
            let printed: String = folded.iter().map(|l| format!("{l}\n")).collect();
            let diff = TextDiff::from_lines(&shown, &printed);
            let changes = diff
                .iter_all_changes()
                .filter(|c| c.tag() != similar::ChangeTag::Equal)
                .count();
            let text = diff
                .unified_diff()
                .context_radius(2)
                .header("README.md", "vib")
                .to_string();
            (changes, text)
        });
        let (_, diff) = diffs
            .into_iter()
            .min_by_key(|(changes, _)| *changes)
            .unwrap_or_default();
        Some(format!(
            "README.md:{}: `$ {}` prints other output than shown:\n{diff}",
            command.line, command.text
        ))
    }
}

#[test]
fn every_command_of_the_readme_prints_the_output_shown() {
    let readme_path = Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let readme = std::fs::read_to_string(&readme_path)
        .unwrap_or_else(|e| panic!("cannot read {readme_path:?}: {e}"));
    let blocks = command_blocks(&readme);
    assert!(
        blocks.len() > 40,
        "only {} command blocks found",
        blocks.len()
    );
    let commands: Vec<&str> = blocks.iter().flatten().map(|c| c.text.as_str()).collect();
    for (skipped, _why) in SKIPPED {
        assert!(
            commands.contains(skipped),
            "SKIPPED names `{skipped}`, which README.md no longer has"
        );
    }
    let shell = Shell::new(prepare_directory(&readme, &blocks));
    // The blocks are independent: two at a time, each block's commands in
    // order (a `vib fmt -w` changes the file the next command reads).
    let failures = Mutex::new(Vec::new());
    let next_block = Mutex::new(blocks.iter().enumerate());
    std::thread::scope(|scope| {
        for _ in 0..2 {
            scope.spawn(|| {
                // The guard is dropped inside `map`: the lock is not held
                // while the block runs.
                let take = || next_block.lock().map(|mut b| b.next()).ok().flatten();
                while let Some((index, block)) = take() {
                    for command in block {
                        if SKIPPED.iter().any(|(skipped, _)| *skipped == command.text) {
                            continue;
                        }
                        if let Some(failure) = shell.check(command) {
                            failures.lock().map(|mut f| f.push((index, failure))).ok();
                        }
                    }
                }
            });
        }
    });
    let mut failures = failures.into_inner().unwrap_or_default();
    failures.sort();
    let _ = std::fs::remove_dir_all(&shell.directory);
    assert!(
        failures.is_empty(),
        "{} of the README's commands print other output than shown (a line `...` matches any run of lines):\n\n{}",
        failures.len(),
        failures
            .into_iter()
            .map(|(_, f)| f)
            .collect::<Vec<_>>()
            .join("\n")
    );
}

#[test]
fn an_ellipsis_matches_any_run_of_lines_and_nothing_else_is_a_wildcard() {
    let shown = |lines: &[&str]| lines.iter().map(|l| l.to_string()).collect::<Vec<_>>();
    let printed = ["a", "b", "c", "d"];
    assert!(shows(&shown(&["a", "b", "c", "d"]), &printed));
    assert!(shows(&shown(&["a", "...", "d"]), &printed));
    assert!(
        shows(&shown(&["a", "  ...", "b", "c", "d"]), &printed),
        "an empty run"
    );
    assert!(shows(&shown(&["…"]), &printed));
    assert!(shows(&shown(&["...", "c", "..."]), &printed));
    assert!(
        !shows(&shown(&["a", "b", "c"]), &printed),
        "a missing last line"
    );
    assert!(
        !shows(&shown(&["a", "a", "b", "c", "d"]), &printed),
        "a repeated line"
    );
    assert!(
        !shows(&shown(&["a", "b (...)", "c", "d"]), &printed),
        "an inline ellipsis"
    );
    assert!(!shows(&shown(&["...", "e"]), &printed));
    assert_eq!(
        abbreviated(&shown(&["a", "...", "d", "x"]), &printed),
        ["a", "...", "d"],
        "the run folded, the missing line left to the diff"
    );
}

#[test]
fn commands_continue_over_backslashes_and_several_share_a_block() {
    let readme =
        "text\n```\n$ vib a \\\n    --b c\nout 1\n$ vib d; echo \"status $?\"\nstatus 0\n```\n";
    let blocks = command_blocks(readme);
    let [block] = blocks.as_slice() else {
        panic!("one block expected")
    };
    let [first, second] = block.as_slice() else {
        panic!("two commands expected")
    };
    assert_eq!((first.line, first.text.as_str()), (3, "vib a --b c"));
    assert_eq!(first.output, ["out 1"]);
    assert_eq!(
        (second.line, second.text.as_str()),
        (6, "vib d; echo \"status $?\"")
    );
    assert_eq!(second.output, ["status 0"]);
}
