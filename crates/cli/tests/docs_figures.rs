//! The figures under `docs/` are the commands' own output, byte for byte: this test runs the
//! commands that make them and compares. After a change to the figures, regenerate them with
//!
//! ```sh
//! RIDEHEIGHT_BLESS=1 cargo test -p rideheight --test docs_figures
//! ```
//!
//! (the figures' font is embedded in the binary, so the PNG files do not depend on the fonts
//! of the machine).

use std::path::{Path, PathBuf};
use std::process::Command;

/// Each figure of `docs/`: the command that writes it and its file in the command's output.
const FIGURES: &[(&[&str], &str)] = &[
    (&["paper"], "fig08-pitch.png"),
    (&["paper"], "fig12-poles.png"),
    (&["digital"], "digital-cost.png"),
];

fn docs() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../docs")
}

fn run(args: &[&str], out: &Path) {
    let status = Command::new(env!("CARGO_BIN_EXE_rideheight"))
        .args(args)
        .arg("--out")
        .arg(out)
        .arg("--quiet")
        .stdout(std::process::Stdio::null())
        .status()
        .expect("the binary runs");
    assert!(status.success(), "rideheight {} failed", args.join(" "));
}

#[test]
fn docs_figures_are_the_commands_output() {
    let bless = std::env::var_os("RIDEHEIGHT_BLESS").is_some();
    let tmp = tempfile::tempdir().unwrap();
    let mut stale = Vec::new();
    let mut ran: Vec<&[&str]> = Vec::new();
    for &(args, file) in FIGURES {
        let dir = tmp.path().join(args.join("-"));
        if !ran.contains(&args) {
            run(args, &dir);
            ran.push(args);
        }
        let made = std::fs::read(dir.join(file)).expect("the command writes the figure");
        let doc = docs().join(file);
        if bless {
            std::fs::write(&doc, &made).unwrap();
        } else if std::fs::read(&doc).ok().as_deref() != Some(made.as_slice()) {
            stale.push(format!("docs/{file} (from `rideheight {}`)", args.join(" ")));
        }
    }
    assert!(
        stale.is_empty(),
        "these figures differ from the commands' output: {}; regenerate with RIDEHEIGHT_BLESS=1 cargo test -p rideheight --test docs_figures",
        stale.join(", ")
    );
}
