//! The C and C++ examples built with the system's compilers against the library this test was
//! built with, and run: plain (their exit status says the move arrived), under AddressSanitizer
//! and UndefinedBehaviorSanitizer, and under valgrind's leak check. A test is skipped, saying so,
//! where the tool is missing.

use std::path::{Path, PathBuf};
use std::process::Command;

fn crate_dir() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// The folder holding `libarmctl_capi.so` built with this test: the test binary's own.
fn library_dir() -> PathBuf {
    let exe = std::env::current_exe().unwrap();
    let dir = exe.parent().unwrap().to_path_buf();
    assert!(
        dir.join("libarmctl_capi.so").exists(),
        "libarmctl_capi.so is not beside {}",
        exe.display()
    );
    dir
}

fn have(tool: &str) -> bool {
    Command::new(tool)
        .arg("--version")
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

/// Compile `source` with `compiler` and `flags`, linking the shared library; the program's path.
fn build(compiler: &str, std: &str, source: &str, flags: &[&str], name: &str) -> PathBuf {
    let lib = library_dir();
    let out = std::env::temp_dir().join(format!("armctl-capi-{}-{name}", std::process::id()));
    let status = Command::new(compiler)
        .arg(std)
        .args(["-Wall", "-Wextra", "-Werror", "-g"])
        .args(flags)
        .arg("-I")
        .arg(crate_dir().join("include"))
        .arg(crate_dir().join(source))
        .arg("-L")
        .arg(&lib)
        .arg("-larmctl_capi")
        .arg(format!("-Wl,-rpath,{}", lib.display()))
        .arg("-lm")
        .arg("-o")
        .arg(&out)
        .status()
        .unwrap();
    assert!(status.success(), "{compiler} {source} failed");
    out
}

fn run(program: &Path, wrapper: &[&str], env: &[(&str, &str)]) -> String {
    let mut cmd = if let Some((first, rest)) = wrapper.split_first() {
        let mut c = Command::new(first);
        c.args(rest).arg(program);
        c
    } else {
        Command::new(program)
    };
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        out.status.success(),
        "{} exited with {:?}:\n{text}",
        program.display(),
        out.status.code()
    );
    text
}

const C: (&str, &str, &str) = ("cc", "-std=c11", "examples/c/closed_loop.c");
const CPP: (&str, &str, &str) = ("c++", "-std=c++17", "examples/cpp/closed_loop.cpp");

#[test]
fn the_examples_build_and_their_moves_arrive() {
    // catches: a header that does not compile as C11 or C++17 (or warns), a wrapper that throws
    // on the fault status, an example whose move no longer arrives (its exit status)
    for (compiler, std, source) in [C, CPP] {
        if !have(compiler) {
            eprintln!("skipped: no {compiler}");
            continue;
        }
        let program = build(compiler, std, source, &[], "plain");
        let text = run(&program, &[], &[]);
        assert!(
            text.contains("arrived") && text.contains("move 0"),
            "{text}"
        );
        // the refusal the example shows comes back typed, with its text
        assert!(
            text.contains("invalid_argument: no built-in arm 'vic-arm'")
                || text.contains("model_error: URDF"),
            "{text}"
        );
        std::fs::remove_file(program).ok();
    }
}

#[test]
fn the_examples_are_clean_under_the_sanitizers() {
    // catches: an out-of-bounds write through a length the library did not check, a use after
    // free in the C++ wrapper's handles, undefined behaviour in the example or the header's types
    for (compiler, std, source) in [C, CPP] {
        if !have(compiler) {
            eprintln!("skipped: no {compiler}");
            continue;
        }
        let flags = [
            "-fsanitize=address,undefined",
            "-fno-sanitize-recover=all",
            "-fno-omit-frame-pointer",
        ];
        let program = build(compiler, std, source, &flags, "asan");
        run(
            &program,
            &[],
            &[
                ("ASAN_OPTIONS", "detect_leaks=1:abort_on_error=1"),
                ("UBSAN_OPTIONS", "print_stacktrace=1:halt_on_error=1"),
            ],
        );
        std::fs::remove_file(program).ok();
    }
}

#[test]
fn valgrind_finds_no_leak_and_no_error() {
    // catches: a handle the library does not free (armctl_*_free), a read of uninitialised memory
    // the library hands back (an event's or a problem's fields left unset)
    if !have("valgrind") {
        eprintln!("skipped: no valgrind");
        return;
    }
    for (compiler, std, source) in [C, CPP] {
        if !have(compiler) {
            continue;
        }
        let program = build(compiler, std, source, &[], "valgrind");
        let text = run(
            &program,
            &[
                "valgrind",
                "--leak-check=full",
                "--errors-for-leak-kinds=definite,indirect",
                "--error-exitcode=3",
                "-q",
            ],
            &[],
        );
        assert!(!text.contains("definitely lost"), "{text}");
        std::fs::remove_file(program).ok();
    }
}
