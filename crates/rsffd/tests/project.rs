//! The project file: a full valid project (CSV and inline pairs), defaults, groups and gauge,
//! overrides, serialisation, and every validation error (typed, one line, naming file and line
//! or component).

use std::path::{Path, PathBuf};

use ffdkit_geom::Vec3;
use ffdkit_rsffd::RsffdError;
use ffdkit_rsffd::constraints::{ConstraintWeights, UniformForm};
use ffdkit_rsffd::project::{Parameters, Project, read_pairs_csv};

fn fixtures() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/project")
}

/// `text` parsed as if it were `fixtures/project/virtual.toml`.
fn parse(text: &str) -> Result<Project, RsffdError> {
    Project::parse(text, &fixtures().join("virtual.toml"))
}

/// 1-based line of the first occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str) -> usize {
    text[..text.find(needle).expect("needle in text")]
        .matches('\n')
        .count()
        + 1
}

const COMPONENTS: &str = r#"
[[component]]
name = "p01"
points = "components/p01.ply"

[[component]]
name = "p02"
points = "components/p02.ply"

[[component]]
name = "p03"
points = "components/p03.ply"
"#;

const PAIRS: &str = r#"
[[correspondence]]
a = "p01"
b = "p02"
pairs = [[0, 0, 0, 1, 1, 1]]
"#;

/// The error's message, checked to be one line naming the virtual project file.
fn message(err: &RsffdError) -> String {
    let m = err.to_string();
    assert!(!m.contains('\n'), "not one line: {m}");
    m
}

#[test]
fn full_valid_project_with_csv_and_inline_pairs() {
    let path = fixtures().join("project.toml");
    let p = Project::load(&path).unwrap();
    let q = &p.parameters;
    assert_eq!((q.degree, q.control_points, q.discrete_points), (3, 5, 80));
    assert_eq!(q.anisotropy, [1.0, 4.0, 8.0]);
    assert_eq!((q.lambda, q.penalty), (0.4, 3.0));
    assert_eq!(
        (
            q.total_elasticity,
            q.uniform_elasticity,
            q.bending,
            q.sigmoid_a
        ),
        (0.01, 0.04, 0.06, 50.0)
    );
    assert_eq!(q.uniform_form, UniformForm::Absolute);
    assert_eq!(
        q.weights,
        ConstraintWeights {
            total: 2.0,
            uniform: 0.5,
            bending: 1.5
        }
    );
    assert_eq!(
        (q.max_iterations, q.constraints, q.twist, q.overlap),
        (500, true, false, true)
    );

    let names: Vec<&str> = p.components.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(names, ["p01", "p02", "p03"]);
    assert_eq!(
        p.components[0].points,
        fixtures().join("components/p01.ply")
    );
    assert_eq!(p.components[0].rest, Some(fixtures().join("flat/p01.ply")));
    assert_eq!(p.components[1].rest, None);
    // Groups: "bottom" = {p01, p02}; p03 alone. No component says fixed, so the first
    // component's group is the gauge.
    assert_eq!(p.groups.len(), 2);
    assert_eq!(
        (p.groups[0].name.as_str(), p.groups[0].members.as_slice()),
        ("bottom", [0, 1].as_slice())
    );
    assert_eq!(p.groups[1].members, [2]);
    assert_eq!(
        [
            p.components[0].group,
            p.components[1].group,
            p.components[2].group
        ],
        [0, 0, 1]
    );
    let fixed: Vec<bool> = p.components.iter().map(|c| c.fixed).collect();
    assert_eq!(fixed, [true, true, false]);

    assert_eq!(p.correspondences.len(), 2);
    let csv = &p.correspondences[0];
    assert_eq!((csv.a, csv.b), (0, 1));
    assert_eq!(csv.source, Some(fixtures().join("pairs/p01-p02.csv")));
    assert_eq!(
        csv.pairs,
        [
            (Vec3::new(0.0, 0.5, 0.0), Vec3::new(0.0, 0.52, 0.01)),
            (Vec3::new(1.0, 0.5, 0.0), Vec3::new(1.0, 0.49, -0.02)),
            (Vec3::new(2.0, 0.5, 0.0), Vec3::new(2.0, 0.5, 0.0)),
        ]
    );
    let inline = &p.correspondences[1];
    assert_eq!((inline.a, inline.b, inline.source.as_ref()), (1, 2, None));
    assert_eq!(
        inline.pairs,
        [
            (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 1.1, 0.0)),
            (Vec3::new(2.5, 1.0, 0.0), Vec3::new(2.5, 1.05, -0.01)),
        ]
    );
    assert_eq!(p.component_index("p03"), Some(2));
    assert_eq!(p.component_index("p04"), None);
}

#[test]
fn missing_parameters_take_the_papers_defaults() {
    let p = parse(&format!("{COMPONENTS}{PAIRS}")).unwrap();
    let q = &p.parameters;
    assert_eq!(*q, Parameters::default());
    // Table 1 and Sect. 5.3.
    assert_eq!((q.degree, q.control_points, q.discrete_points), (3, 4, 100));
    assert_eq!(q.anisotropy, [1.0, 5.0, 10.0]);
    assert_eq!((q.lambda, q.penalty), (0.5, 5.0));
    assert_eq!(
        (
            q.total_elasticity,
            q.uniform_elasticity,
            q.bending,
            q.sigmoid_a
        ),
        (0.005, 0.05, 0.05, 100.0)
    );
    assert_eq!(
        q.weights,
        ConstraintWeights {
            total: 1.0,
            uniform: 1.0,
            bending: 1.0
        }
    );
    assert_eq!(
        (q.max_iterations, q.constraints, q.twist, q.overlap),
        (10_000, true, true, true)
    );
    assert_eq!(q.uniform_form, UniformForm::Relative);
    // Partial tables keep the other defaults.
    let p = parse(&format!(
        "[parameters]\npenalty = 2\nweights = {{ bending = 3.0 }}\n{COMPONENTS}{PAIRS}"
    ))
    .unwrap();
    assert_eq!(p.parameters.penalty, 2.0);
    assert_eq!(
        p.parameters.weights,
        ConstraintWeights {
            total: 1.0,
            uniform: 1.0,
            bending: 3.0
        }
    );
    assert_eq!(p.parameters.lambda, 0.5);
    // Gauge without groups: the first component alone is fixed.
    assert_eq!(
        p.components.iter().map(|c| c.fixed).collect::<Vec<_>>(),
        [true, false, false]
    );
}

#[test]
fn an_explicitly_fixed_component_is_the_gauge() {
    let text = format!("{COMPONENTS}{PAIRS}").replace(
        "name = \"p03\"\npoints = \"components/p03.ply\"",
        "name = \"p03\"\npoints = \"components/p03.ply\"\nfixed = true",
    );
    let p = parse(&text).unwrap();
    assert_eq!(
        p.components.iter().map(|c| c.fixed).collect::<Vec<_>>(),
        [false, false, true]
    );
}

#[test]
fn fixed_propagates_to_the_whole_group() {
    let text = format!("{COMPONENTS}{PAIRS}")
        .replace(
            "points = \"components/p01.ply\"",
            "points = \"components/p01.ply\"\ngroup = \"g\"",
        )
        .replace(
            "points = \"components/p03.ply\"",
            "points = \"components/p03.ply\"\ngroup = \"g\"\nfixed = true",
        );
    let p = parse(&text).unwrap();
    assert_eq!(
        p.components.iter().map(|c| c.fixed).collect::<Vec<_>>(),
        [true, false, true]
    );
    assert_eq!(p.groups[0].members, [0, 2]);
}

#[test]
fn a_group_mixing_fixed_and_free_is_an_error() {
    let text = format!("{COMPONENTS}{PAIRS}")
        .replace(
            "points = \"components/p01.ply\"",
            "points = \"components/p01.ply\"\ngroup = \"g\"\nfixed = false",
        )
        .replace(
            "points = \"components/p02.ply\"",
            "points = \"components/p02.ply\"\ngroup = \"g\"\nfixed = true",
        );
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(&err, RsffdError::MixedGroup { group, fixed, free, .. } if group == "g" && fixed == "p02" && free == "p01"),
        "{err:?}"
    );
    assert!(message(&err).contains("virtual.toml"));
}

#[test]
fn unknown_component_names_file_line_and_name() {
    let pairs = PAIRS.replace("b = \"p02\"", "b = \"p09\"");
    let text = format!("{COMPONENTS}{pairs}");
    let err = parse(&text).unwrap_err();
    let expected = line_of(&text, "b = \"p09\"");
    assert!(
        matches!(&err, RsffdError::UnknownComponent { line, name, known, .. }
            if *line == expected && name == "p09" && known == "p01, p02, p03"),
        "{err:?}"
    );
    assert!(
        message(&err).contains(&format!("virtual.toml:{expected}:")),
        "{err}"
    );
}

#[test]
fn duplicate_and_invalid_names_are_errors() {
    let text = format!("{COMPONENTS}{PAIRS}").replace("name = \"p03\"", "name = \"p01\"");
    let err = parse(&text).unwrap_err();
    let second = text.rfind("name = \"p01\"").unwrap();
    let expected = text[..second].matches('\n').count() + 1;
    assert!(
        matches!(&err, RsffdError::DuplicateComponent { line, name, .. } if *line == expected && name == "p01"),
        "{err:?}"
    );

    for bad in ["../evil", "", ".hidden", "a b"] {
        let text =
            format!("{COMPONENTS}{PAIRS}").replace("name = \"p03\"", &format!("name = \"{bad}\""));
        let err = parse(&text).unwrap_err();
        assert!(
            matches!(&err, RsffdError::InvalidComponentName { name, .. } if name == bad),
            "{err:?}"
        );
    }
}

#[test]
fn a_component_paired_with_itself_is_an_error() {
    let text = format!(
        "{COMPONENTS}{}",
        PAIRS.replace("b = \"p02\"", "b = \"p01\"")
    );
    assert!(
        matches!(parse(&text), Err(RsffdError::SelfCorrespondence { name, .. }) if name == "p01")
    );
}

#[test]
fn missing_cloud_files_name_the_component() {
    let text = format!("{COMPONENTS}{PAIRS}").replace("components/p02.ply", "components/nope.ply");
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(&err, RsffdError::MissingFile { component, what: "points", path, line, .. }
            if component == "p02" && path.ends_with("components/nope.ply") && *line == line_of(&text, "nope")),
        "{err:?}"
    );
    assert!(message(&err).contains("p02"));
    let text = format!("{COMPONENTS}{PAIRS}").replace(
        "points = \"components/p03.ply\"",
        "points = \"components/p03.ply\"\nrest = \"flat/p03.ply\"",
    );
    assert!(
        matches!(parse(&text), Err(RsffdError::MissingFile { what: "rest", component, .. }) if component == "p03")
    );
}

#[test]
fn no_components_or_no_correspondences_are_errors() {
    assert!(matches!(parse(PAIRS), Err(RsffdError::NoComponents { .. })));
    assert!(matches!(
        parse(COMPONENTS),
        Err(RsffdError::NoCorrespondences { .. })
    ));
    assert!(matches!(
        parse("[parameters]\n"),
        Err(RsffdError::NoComponents { .. })
    ));
}

#[test]
fn malformed_pairs_files_name_file_and_line() {
    let cases = [
        ("bad-columns.csv", 3, "5 columns"),
        ("nan.csv", 4, "column az"),
        ("bad-header.csv", 1, "header"),
    ];
    for (file, expected_line, fragment) in cases {
        let text = format!(
            "{COMPONENTS}{}",
            PAIRS.replace("[[0, 0, 0, 1, 1, 1]]", &format!("\"pairs/{file}\""))
        );
        let err = parse(&text).unwrap_err();
        match &err {
            RsffdError::PairsFile {
                file: f,
                line,
                message: m,
            } => {
                assert!(
                    f.ends_with(file) && *line == expected_line && m.contains(fragment),
                    "{err}"
                );
            }
            other => panic!("{file}: expected PairsFile, got {other:?}"),
        }
        assert!(
            message(&err).contains(&format!("{file}:{expected_line}:")),
            "{err}"
        );
    }
    let err = read_pairs_csv(&fixtures().join("pairs/absent.csv")).unwrap_err();
    assert!(
        matches!(err, RsffdError::PairsFile { line: 0, .. }),
        "{err:?}"
    );
}

#[test]
fn malformed_inline_pairs_are_errors() {
    for (pairs, fragment) in [
        ("[[0, 0, 0, 1, 1]]", "pair 1 is not a row of 6"),
        (
            "[[0, 0, 0, 1, 1, 1], [0, 0, nan, 1, 1, 1]]",
            "pair 2, column az",
        ),
        (
            "[[0, 0, \"x\", 1, 1, 1]]",
            "pair 1, column az: not a number",
        ),
        ("[]", "empty"),
        ("42", "(found integer)"),
    ] {
        let text = format!(
            "{COMPONENTS}{}",
            PAIRS.replace("[[0, 0, 0, 1, 1, 1]]", pairs)
        );
        let err = parse(&text).unwrap_err();
        let at = line_of(&text, "pairs =");
        assert!(
            matches!(&err, RsffdError::InlinePairs { line, message, .. } if *line == at && message.contains(fragment)),
            "{pairs}: {err:?}"
        );
    }
}

#[test]
fn out_of_range_parameters_are_errors() {
    for (setting, key) in [
        ("penalty = 0.5", "penalty"),
        ("total_elasticity = -0.1", "total_elasticity"),
        ("uniform_elasticity = -1", "uniform_elasticity"),
        ("bending = nan", "bending"),
        ("degree = 0", "degree"),
        ("control_points = 3", "control_points"),
        ("discrete_points = 1", "discrete_points"),
        ("sigmoid_a = 0", "sigmoid_a"),
        ("lambda = 0", "lambda"),
        ("anisotropy = [1, -5, 10]", "anisotropy"),
        ("weights = { uniform = -1 }", "weights.uniform"),
    ] {
        let text = format!("[parameters]\n{setting}\n{COMPONENTS}{PAIRS}");
        let err = parse(&text).unwrap_err();
        assert!(
            matches!(&err, RsffdError::ProjectParameter { key: k, .. } if *k == key),
            "{setting}: {err:?}"
        );
        assert!(message(&err).contains(key));
    }
}

#[test]
fn syntax_errors_and_unknown_keys_name_the_line() {
    let text = format!("[parameters]\npenalty = 5.0\npenalti = 4.0\n{COMPONENTS}{PAIRS}");
    let err = parse(&text).unwrap_err();
    assert!(
        matches!(&err, RsffdError::ProjectSyntax { line: Some(3), message, .. } if message.contains("penalti")),
        "{err:?}"
    );
    assert!(message(&err).contains("virtual.toml:3:"), "{err}");
    let err = parse("[[component]\nname = 1\n").unwrap_err();
    assert!(
        matches!(&err, RsffdError::ProjectSyntax { line: Some(1), .. }),
        "{err:?}"
    );
    let text = format!("{COMPONENTS}{PAIRS}").replace("name = \"p02\"", "name = 2");
    assert!(matches!(
        parse(&text),
        Err(RsffdError::ProjectSyntax { line: Some(_), .. })
    ));
}

#[test]
fn unreadable_project_file_is_an_error() {
    let err = Project::load(fixtures().join("absent.toml")).unwrap_err();
    assert!(
        matches!(&err, RsffdError::ProjectRead { file, .. } if file.ends_with("absent.toml")),
        "{err:?}"
    );
    assert!(!err.to_string().contains('\n'));
}

#[test]
fn parameters_serialise_and_read_back() {
    let p = Project::load(fixtures().join("project.toml")).unwrap();
    let json = serde_json::to_value(&p.parameters).unwrap();
    assert_eq!(json["penalty"], 3.0);
    assert_eq!(json["uniform_form"], "absolute");
    assert_eq!(json["weights"]["uniform"], 0.5);
    let back: Parameters = serde_json::from_value(json).unwrap();
    assert_eq!(back, p.parameters);
    let toml_text = toml::to_string(&p.parameters).unwrap();
    assert_eq!(
        toml::from_str::<Parameters>(&toml_text).unwrap(),
        p.parameters
    );
    let c = p.parameters.constraint_params();
    assert_eq!(
        (
            c.total_threshold,
            c.uniform_threshold,
            c.bending_threshold,
            c.sigmoid_a
        ),
        (0.01, 0.04, 0.06, 50.0)
    );
    assert_eq!(c.uniform_form, UniformForm::Absolute);
}
