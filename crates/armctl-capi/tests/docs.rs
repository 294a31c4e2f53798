//! The pages a C user reads say what the library does.

use armctl::control::FaultReason;

fn read(page: &str) -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/").to_string() + page)
        .unwrap()
}

#[test]
fn the_faults_page_lists_every_cause() {
    // catches: a fault reason added to the controller without its row, a row with a stale name
    let page = read("faults.md");
    let rows: Vec<&str> = page
        .lines()
        .filter_map(|l| l.strip_prefix("| `"))
        .filter_map(|l| l.split('`').next())
        .collect();
    for name in FaultReason::NAMES {
        assert!(
            rows.contains(&name),
            "docs/faults.md has no row for the cause `{name}`"
        );
    }
    assert_eq!(
        rows.iter()
            .filter(|r| FaultReason::NAMES.contains(r))
            .count(),
        FaultReason::NAMES.len(),
        "{rows:?}"
    );
}

#[test]
fn the_c_page_names_the_functions_it_walks_through() {
    // catches: a function renamed in the library while the walk-through keeps the old name
    let page = read("c_api.md");
    let header =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/include/armctl.h")).unwrap();
    for word in page
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| w.starts_with("armctl_") && !w.ends_with('_'))
    {
        assert!(
            header.contains(&format!("{word}(")),
            "docs/c_api.md names `{word}`, which the header does not declare"
        );
    }
}
