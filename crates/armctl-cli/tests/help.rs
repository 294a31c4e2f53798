//! `armctl --help` and each subcommand's help say what it does and give examples, and every
//! example in them runs (from a folder holding a copy of the repository's `examples/`).

use std::path::{Path, PathBuf};
use std::process::Command;

fn bin() -> &'static str {
    env!("CARGO_BIN_EXE_armctl")
}

fn help(args: &[&str]) -> String {
    let out = Command::new(bin())
        .args(args)
        .arg("--help")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{args:?} --help: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).unwrap()
}

/// The subcommands `armctl --help` lists.
fn subcommands(top: &str) -> Vec<String> {
    top.split("Commands:")
        .nth(1)
        .unwrap()
        .split("\n\n")
        .next()
        .unwrap()
        .lines()
        .filter_map(|l| l.split_whitespace().next())
        .filter(|c| *c != "help")
        .map(str::to_string)
        .collect()
}

/// The examples a help page shows: lines `$ armctl ...` (an "Examples:" block), and
/// `` Example: `armctl ...` `` in a description.
fn examples(text: &str) -> Vec<String> {
    let mut out: Vec<String> = text
        .lines()
        .filter_map(|l| l.trim_start().strip_prefix("$ "))
        .map(str::to_string)
        .collect();
    for part in text.split("Example: `").skip(1) {
        if let Some(cmd) = part.split('`').next().filter(|c| c.starts_with("armctl ")) {
            out.push(cmd.to_string());
        }
    }
    out.dedup();
    out
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let dest = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &dest);
        } else {
            std::fs::copy(e.path(), dest).unwrap();
        }
    }
}

/// Every help page describes its command and shows how to call it (catches a subcommand added
/// without help or examples).
#[test]
fn every_help_says_what_and_shows_how() {
    // both ways of writing an example are found
    assert_eq!(
        examples(
            "Run it.\n\nExample: `armctl demo --out o`\n\nExamples:\n  $ armctl plan p.json\n"
        ),
        ["armctl plan p.json", "armctl demo --out o"]
    );
    let top = help(&[]);
    assert!(
        top.contains("Blanchard") && top.contains("Examples:"),
        "{top}"
    );
    let subs = subcommands(&top);
    for want in ["demo", "run", "plan"] {
        assert!(
            subs.iter().any(|s| s == want),
            "{want} missing from {subs:?}"
        );
    }
    for s in &subs {
        let h = help(&[s]);
        let ex = examples(&h);
        assert!(!ex.is_empty(), "armctl {s} --help shows no example:\n{h}");
        assert!(
            ex.iter().all(|e| e.contains(&format!("armctl {s}"))),
            "{s}: {ex:?}"
        );
        assert!(
            h.lines().next().unwrap().len() > 20,
            "{s}: no description:\n{h}"
        );
    }
}

/// Every example of every help page runs and succeeds, as written, in a shell (catches an
/// example that has gone stale: a renamed flag, a missing file).
#[test]
fn every_example_in_the_help_runs() {
    let dir = std::env::temp_dir().join(format!("armctl-help-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples"),
        &dir.join("examples"),
    );
    let bin_dir: PathBuf = Path::new(bin()).parent().unwrap().to_path_buf();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let top = help(&[]);
    let mut all = examples(&top);
    for s in subcommands(&top) {
        all.extend(examples(&help(&[&s])));
    }
    assert!(all.len() >= 7, "{all:?}");
    for ex in &all {
        let out = Command::new("sh")
            .arg("-c")
            .arg(ex)
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "`{ex}` failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// The commands the README shows under "The commands" run and succeed as written (catches a
/// README that has drifted from the command line).
#[test]
fn the_readme_commands_run() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let block = readme
        .split("## The commands")
        .nth(1)
        .expect("a section \"The commands\"")
        .split("```sh")
        .nth(1)
        .unwrap()
        .split("```")
        .next()
        .unwrap();
    let commands: Vec<&str> = block
        .lines()
        .map(|l| l.split("  #").next().unwrap().trim())
        .filter(|l| !l.is_empty())
        .collect();
    assert!(
        commands.len() >= 6 && commands.iter().all(|c| c.contains("armctl ")),
        "{commands:?}"
    );
    for sub in ["armctl demo", "armctl run", "armctl plan", "armctl sweep"] {
        assert!(
            commands.iter().any(|c| c.contains(sub)),
            "{sub} missing from {commands:?}"
        );
    }
    let dir = std::env::temp_dir().join(format!("armctl-readme-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    copy_dir(&root.join("examples"), &dir.join("examples"));
    let bin_dir: PathBuf = Path::new(bin()).parent().unwrap().to_path_buf();
    let path = format!(
        "{}:{}",
        bin_dir.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for c in &commands {
        let out = Command::new("sh")
            .arg("-c")
            .arg(c)
            .current_dir(&dir)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "`{c}` failed:\n{}\n{}",
            String::from_utf8_lossy(&out.stdout),
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}
