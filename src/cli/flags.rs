//! The flag that gives each library [`Setting`]: the library's errors and
//! notes name settings as values, and `cli` renders them with these
//! spellings (`--dt` for [`Setting::Dt`]).

use crate::setting::Setting;

/// The command-line flag of a setting.
pub fn flag(setting: Setting) -> &'static str {
    match setting {
        Setting::Dt => "--dt",
        Setting::Every => "--every",
        Setting::Rtol => "--rtol",
        Setting::Atol => "--atol",
        Setting::TEnd => "--t-end",
        Setting::Method => "--method",
        Setting::At => "--at",
        Setting::Linear => "--linear",
        Setting::Input => "--input",
        Setting::Omega => "--omega",
        Setting::Param => "--param",
    }
}
