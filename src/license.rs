//! The Symbolica licence key from the environment.
//!
//! Without a key Symbolica runs as a restricted instance: one Symbolica thread per
//! user, so a second process (a second build script running eomgen, rust-analyzer
//! running one while cargo runs another, a parallel `make`) aborts. A key (hobbyist
//! keys are free: <https://symbolica.io/license/>) in `SYMBOLICA_LICENSE` lifts the
//! limit; it must reach Symbolica before any other call, which [`from_env`] does. The
//! CLI and [`crate::Generator`] call it first.

use std::sync::OnceLock;

/// Symbolica refused the key in `SYMBOLICA_LICENSE`.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the Symbolica license key in `SYMBOLICA_LICENSE` was not accepted: {reason}")]
pub struct LicenseError {
    /// Symbolica's reason.
    pub reason: String,
}

/// Registers the key in `SYMBOLICA_LICENSE` with Symbolica, if the variable is set and
/// not empty; `Ok(true)` when a key was registered, `Ok(false)` when there is none.
///
/// Only the first call in a process acts (Symbolica takes a key only before its first
/// use); later calls return its result.
pub fn from_env() -> Result<bool, LicenseError> {
    static RESULT: OnceLock<Result<bool, LicenseError>> = OnceLock::new();
    RESULT
        .get_or_init(|| match std::env::var("SYMBOLICA_LICENSE") {
            Ok(key) if !key.trim().is_empty() => symbolica::license::LicenseManager::set_license_key(key.trim())
                .map(|_| true)
                .map_err(|e| LicenseError { reason: e.to_string() }),
            _ => Ok(false),
        })
        .clone()
}
