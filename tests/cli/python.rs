//! The Python package's tests (`python/test.sh`: build into a virtual
//! environment, then pytest), so that `cargo test` runs them too. They
//! compare the environments with this build's `srmr` binary.

use std::process::Command;

#[test]
fn python_package() {
    let _heavy = crate::heavy();
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/python/test.sh");
    let out = Command::new("bash")
        .arg(script)
        .env("SRMR_BIN", env!("CARGO_BIN_EXE_srmr"))
        .output()
        .unwrap_or_else(|e| panic!("cannot run {script}: {e} (it needs bash and python3)"));
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(out.status.success(), "python/test.sh failed:\n{text}");
    println!("{text}");
}
