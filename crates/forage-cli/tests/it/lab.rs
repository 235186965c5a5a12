//! `forage lab` run for real: it writes one self-contained page (the module and the scenario
//! inlined, nothing fetched), under 3 MB, at the default place or `--out`, atomically, and joins
//! the output folder's files. (The page itself runs in a real browser in `tests/browser/`.)

use super::cli::{SHORT, check_error, forage, read, write};

/// The page's size limit (the issue's: a page to mail or host anywhere).
const MAX_BYTES: u64 = 3_000_000;

/// The scenario text the page embeds, decoded from its JSON string.
fn embedded_scenario(html: &str) -> String {
    let start =
        html.find("const FORAGE_LAB_SCENARIO = ").expect("the scenario mark") + "const FORAGE_LAB_SCENARIO = ".len();
    let end = start + html[start..].find(";\n").expect("the end of the scenario");
    serde_json::from_str::<String>(&html[start..end].replace("<\\/", "</")).expect("a JSON string")
}

#[test]
fn forage_lab_writes_the_page_with_the_scenario_resolved() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    for (args, path, name) in [
        (&["lab"][..], "forage-out/fig3/lab.html", "fig3"),
        (&["lab", "short.toml"][..], "forage-out/short/lab.html", "short"),
        (&["lab", "fig15", "--out", "here/page.html"][..], "here/page.html", "fig15"),
    ] {
        let run = forage(tmp.path(), args);
        assert_eq!(run.code(), 0, "{args:?}: {}", run.stderr());
        let file = tmp.path().join(path);
        assert!(run.stdout().contains(path), "{args:?}: {}", run.stdout());
        let size = std::fs::metadata(&file).unwrap().len();
        assert!(size < MAX_BYTES, "{args:?}: {size} bytes");
        let html = read(&file);
        assert!(!html.contains("__FORAGE_LAB_"), "{args:?}: a mark is left");
        for remote in ["http://", "https://", " src=", " href="] {
            assert!(!html.contains(remote), "{args:?}: the page refers to {remote}");
        }
        // The page opens with the scenario as `forage show` resolves it.
        let shown = forage(tmp.path(), &["show", args.get(1).copied().unwrap_or("fig3")]);
        assert_eq!(embedded_scenario(&html), shown.stdout(), "{args:?}");
        assert!(embedded_scenario(&html).contains(&format!("name = \"{name}\"")));
        let leftovers: Vec<_> = std::fs::read_dir(file.parent().unwrap())
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
            .collect();
        assert!(leftovers.is_empty(), "{args:?}: {leftovers:?}");
    }
}

#[test]
fn the_page_joins_its_output_folder() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "short.toml", SHORT);
    let run = forage(tmp.path(), &["run", "short.toml", "--quiet"]);
    assert_eq!(run.code(), 0, "{}", run.stderr());
    let lab = forage(tmp.path(), &["lab", "short.toml"]);
    assert_eq!(lab.code(), 0, "{}", lab.stderr());
    let manifest = read(tmp.path().join("forage-out/short/.forage"));
    assert!(manifest.lines().any(|l| l == "lab.html"), "{manifest}");
    // The next job into the folder removes the page with the rest.
    let again = forage(tmp.path(), &["run", "short.toml", "--quiet"]);
    assert_eq!(again.code(), 0, "{}", again.stderr());
    assert!(!tmp.path().join("forage-out/short/lab.html").exists());
}

#[test]
fn a_bad_scenario_or_path_is_refused_with_its_place() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "bad.toml", "[world]\nrobots = \"x\"\n");
    let run = forage(tmp.path(), &["lab", "bad.toml"]);
    check_error(&run, 2, &["error: bad.toml:2:10: `world.robots`: invalid type", "expected a whole number"]);
    let missing = forage(tmp.path(), &["lab", "nope"]);
    check_error(&missing, 2, &["nope"]);
    assert!(!tmp.path().join("forage-out").exists(), "nothing may be written");
}
