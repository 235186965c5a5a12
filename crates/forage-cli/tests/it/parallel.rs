//! One large run spread over two threads inside each step gives the same bytes as on one
//! thread: `forage run` with one run of 20,000 robots and `--threads 1` against `--threads 2`.

use super::cli::{forage, write};

/// 20,000 robots at the paper's densities, one run of 200 steps with a phase change, the
/// ratio model (which also reads the tasks of the robots in view).
const LARGE: &str = r#"
name = "large"
runs = 1
seed = 4
[world]
arena_area_m2 = 315000.0
robots = 20000
pucks = 50000
[[phase]]
steps = 100
red_fraction = 0.3
[[phase]]
steps = 100
red_fraction = 0.8
[[variant]]
name = "Ratio"
policy = "ratio"
"#;

#[test]
fn a_large_run_is_byte_identical_on_one_and_two_threads() {
    let tmp = tempfile::tempdir().unwrap();
    write(tmp.path(), "large.toml", LARGE);
    for threads in ["1", "2"] {
        let run = forage(tmp.path(), &["run", "large.toml", "--threads", threads, "--out", threads, "--quiet"]);
        assert_eq!(run.code(), 0, "{}", run.stderr());
    }
    for file in ["timeseries.csv", "robots.csv", "summary.json"] {
        let one = std::fs::read(tmp.path().join("1").join(file)).unwrap();
        let two = std::fs::read(tmp.path().join("2").join(file)).unwrap();
        assert!(one == two, "{file} differs between --threads 1 and --threads 2");
    }
}
