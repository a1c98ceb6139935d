//! External programs the tests drive for real (Graphviz's `dot`, a headless Chromium):
//! found on PATH, or installed from Debian's packages when the test runs as root on a
//! Debian machine (as CI does). A test that needs one fails, naming the package, if it
//! cannot be had: it never passes without the tool.

use std::process::Command;

/// The path of `program`, installing Debian package `package` if it is missing.
pub fn require(program: &str, package: &str) -> String {
    // Tests run in parallel: two installing at once would meet dpkg's lock, and one fail.
    static INSTALLING: std::sync::Mutex<()> = std::sync::Mutex::new(());
    let _one_at_a_time = INSTALLING.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(p) = which(program) {
        return p;
    }
    // Try without refreshing the package lists first; refresh only if that fails.
    let _ = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "(apt-get install -y -qq {package} || (apt-get update -qq && apt-get install -y -qq {package})) >/dev/null 2>&1"
        ))
        .env("DEBIAN_FRONTEND", "noninteractive")
        .status();
    which(program).unwrap_or_else(|| {
        panic!("`{program}` is needed: install Debian's `{package}` (`apt-get install {package}`)")
    })
}

fn which(program: &str) -> Option<String> {
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!("command -v {program}"))
        .output()
        .ok()?;
    let path = String::from_utf8_lossy(&out.stdout).trim().to_string();
    (out.status.success() && !path.is_empty()).then_some(path)
}
