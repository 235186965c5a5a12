//! Scenario files: the TOML format (every key optional, unknown keys refused), its conversion
//! into a validated [`Scenario`], and back into a fully resolved file. Errors name the file, the
//! line and column, and the key, and say what was expected.
//!
//! Pure: text in, `Scenario` or `ScenarioError` out. Reading the file is the caller's job.
//!
//! The text is parsed once, into the TOML parser's spanned document. The schema (`file`) is
//! deserialized from that document, with the key path of a failure tracked as it goes; the
//! resolution (`resolve`, `sweep`) reports a problem by key path, and the document's spans
//! (`locate`) place it in the text.

mod defaults;
mod file;
mod locate;
mod resolve;
mod sweep;
mod write;

pub use file::{EnergyFile, PhaseFile, RobotFile, ScenarioFile, SweepFile, VariantFile, WorldFile};
pub use locate::ScenarioError;
pub use write::to_toml;

use crate::model::scenario::Scenario;

/// The scenario every key's default describes: fig3.
pub fn defaults() -> Scenario {
    parse("", "defaults").expect("the defaults are a valid scenario")
}

/// Parses and validates a scenario file's text. `origin` names it in error messages.
pub fn parse(text: &str, origin: &str) -> Result<Scenario, ScenarioError> {
    let doc = toml::de::DeTable::parse(text).map_err(|e| {
        let offset = e.span().map(|s| s.start);
        ScenarioError::at(origin, text, offset, None, format!("invalid TOML: {}", e.message().trim()))
    })?;
    let file: ScenarioFile =
        serde_path_to_error::deserialize(toml::de::Deserializer::from(doc.clone())).map_err(|e| {
            let key = locate::serde_path_string(e.path());
            let e = e.into_inner();
            ScenarioError::at(origin, text, e.span().map(|s| s.start), key, e.message().trim().to_string())
        })?;
    resolve::resolve(&file, origin).map_err(|p| {
        let offset = locate::span_start(doc.get_ref(), &p.path);
        ScenarioError::at(origin, text, offset, Some(locate::path_string(&p.path)), p.message)
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::scenario::Variant;

    fn err(text: &str) -> ScenarioError {
        parse(text, "test.toml").expect_err("this scenario should be refused")
    }

    #[test]
    fn an_empty_file_is_fig3() {
        let s = parse("", "x.toml").unwrap();
        assert_eq!(s.name, "x");
        assert_eq!(s.runs, 20);
        assert_eq!(s.world.robots, 20);
        assert_eq!(s.world.pucks, 50);
        assert_eq!(s.phases.len(), 3);
        assert_eq!(s.total_steps(), 3000);
        let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["History1", "History2", "Ratio"]);
        assert!((s.world.arena_radius_m() - 10.0134).abs() < 1e-4);
    }

    #[test]
    fn resolved_file_round_trips() {
        let text = r#"
            name = "rt"
            runs = 3
            [world]
            robots = 30
            [[phase]]
            steps = 10
            red_fraction = 0.25
            [[variant]]
            name = "H2"
            policy = "history2"
            estimate_weights = "oldest"
            [variant.robot]
            camera_half_angle_deg = 10.0
            [[variant]]
            name = "R"
            policy = "ratio"
            ratio_switch = "always"
        "#;
        let first = parse(text, "rt.toml").unwrap();
        let written = to_toml(&first);
        let second = parse(&written, "rt.toml").unwrap();
        assert_eq!(first, second, "resolved file:\n{written}");
        assert_eq!(second.variants[0].robot.camera_half_angle_deg, 10.0);
        assert_eq!(second.variants[1].robot.camera_half_angle_deg, 30.0);
    }

    #[test]
    fn a_sweep_crosses_every_variant_with_every_value() {
        let text = r#"
            [sweep]
            key = "history_length"
            label = "L"
            values = [5, 10]
            [[variant]]
            name = "History1"
            [[variant]]
            name = "History2"
            policy = "history2"
        "#;
        let s = parse(text, "sweep.toml").unwrap();
        let names: Vec<&str> = s.variants.iter().map(|v| v.name.as_str()).collect();
        assert_eq!(names, ["History1 L=5", "History1 L=10", "History2 L=5", "History2 L=10"]);
        assert_eq!(s.variants[1].history_length, 10);
        assert_eq!(s.variants[3].sweep.as_ref().unwrap().base, "History2");
        let again = parse(&to_toml(&s), "sweep.toml").unwrap();
        assert_eq!(s, again, "{}", to_toml(&s));
    }

    #[test]
    fn sweeps_reach_robot_world_and_phase_keys() {
        let check = |key: &str, values: &str, probe: &dyn Fn(&Variant) -> f64, want: &[f64]| {
            let text = format!("[sweep]\nkey = \"{key}\"\nvalues = {values}\n[[variant]]\nname = \"H\"\n");
            let s = parse(&text, "t").unwrap_or_else(|e| panic!("{e}"));
            let got: Vec<f64> = s.variants.iter().map(probe).collect();
            assert_eq!(got, want, "{key}");
            assert_eq!(parse(&to_toml(&s), "t").unwrap(), s, "{key} round trip");
        };
        check("robot.vision_period_steps", "[2, 3]", &|v| v.robot.vision_period_steps.into(), &[2.0, 3.0]);
        check("world.pucks", "[10, 150]", &|v| v.world.pucks as f64, &[10.0, 150.0]);
        check("phase.red_fraction", "[0.1, 0.9]", &|v| v.phases[2].red_fraction, &[0.1, 0.9]);
        check("robot.camera_half_angle_deg", "[10, 30.0]", &|v| v.robot.camera_half_angle_deg, &[10.0, 30.0]);
    }

    /// (scenario text, expected line, expected key, words the message must contain)
    #[test]
    fn bad_input_is_located() {
        let cases: &[(&str, Option<usize>, &str, &str)] = &[
            ("runs = 5\n[world]\nrobotz = 3\n", Some(3), "world.robotz", "unknown field"),
            ("[world]\nrobots = -5\n", Some(2), "world.robots", "from 1 to"),
            ("[world]\nrobots = \"many\"\n", Some(2), "world.robots", "invalid type"),
            ("[[phase]]\nsteps = 10\nred_fraction = 1.5\n", Some(3), "phase[1].red_fraction", "fraction"),
            ("[[phase]]\nsteps = 10\n", Some(1), "phase[1].red_fraction", "needs `red_fraction`"),
            ("[[variant]]\nname = \"a\"\npolicy = \"nope\"\n", Some(3), "variant[1].policy", "unknown variant"),
            ("[[variant]]\nname = \"a\"\n[[variant]]\nname = \"a\"\n", Some(4), "variant[2].name", "used twice"),
            (
                "[[variant]]\npolicy = \"ratio\"\nthresholds = \"even\"\n",
                Some(3),
                "variant[1].thresholds",
                "applies only",
            ),
            ("[robot]\ncamera_half_angle_deg = 181.0\n", Some(2), "robot.camera_half_angle_deg", "at most 180"),
            ("[world]\narena_area_m2 = 1.0\nrobots = 100\n", Some(3), "world.robots", "do not fit"),
            (
                "[[variant]]\nname = \"big\"\n[variant.world]\nrobots = 100000\n",
                Some(4),
                "variant[1].world.robots",
                "do not fit",
            ),
            ("seed = -1\n", Some(1), "seed", "from 0"),
            ("runs = 0\n", Some(1), "runs", "from 1"),
            ("phase = []\n", Some(1), "phase", "at least one"),
            ("variant = []\n", Some(1), "variant", "at least one"),
            ("[robot]\nvision_period_steps = 0\n", Some(2), "robot.vision_period_steps", "from 1"),
            ("[[variant]]\nhistory_length = 0\n", Some(2), "variant[1].history_length", "from 1"),
            ("[robot]\nir_range_m = nan\n", Some(2), "robot.ir_range_m", "found NaN"),
            ("[robot]\ncamera_range_m = inf\n", Some(2), "robot.camera_range_m", "found inf"),
            ("runs = = 3\n", Some(1), "", "invalid"),
            ("[robot]\ndiameter_m = \"big\"\n", Some(2), "robot.diameter_m", "expected a number"),
            ("[[variant]]\npolicy = \"greedy\"\n", Some(2), "variant[1].policy", "`history1`, `history2`"),
            ("[sweep]\nkey = \"robot.nope\"\nvalues = [1]\n", Some(2), "sweep.key", "unknown field"),
            ("[sweep]\nkey = \"policy\"\nvalues = [\"ratio\"]\n", Some(2), "sweep.key", "cannot sweep"),
            (
                "[sweep]\nkey = \"history_length\"\nvalues = [5, 0]\n",
                Some(3),
                "sweep.values",
                "with `history_length` = 0",
            ),
            ("[sweep]\nkey = \"history_length\"\nvalues = []\n", Some(3), "sweep.values", "at least one"),
            ("[sweep]\nkey = \"history_length\"\nvalues = [5, 5]\n", Some(3), "sweep.values", "twice"),
            ("[sweep]\nvalues = [5]\n", Some(1), "sweep", "needs `key`"),
            (
                "[sweep]\nkey = \"history_length\"\nvalues = [5]\nlabels = \"L\"\n",
                Some(4),
                "sweep.labels",
                "unknown field",
            ),
        ];
        for &(text, line, key, words) in cases {
            let e = err(text);
            assert_eq!(e.line, line, "{text:?} → {e}");
            if !key.is_empty() {
                assert_eq!(e.key.as_deref(), Some(key), "{text:?} → {e}");
            }
            assert!(e.to_string().contains(words), "{text:?} → {e} (want {words:?})");
            assert!(e.to_string().starts_with("test.toml:"), "{e}");
        }
    }
}
