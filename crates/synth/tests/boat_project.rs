//! A written boat is a project `ffdkit_rsffd::project::Project` reads back whole: every plank a
//! component (its cloud and truth written, `p01` fixed), every correspondence with its pairs in
//! order, the default parameters.

use ffdkit_geom::io::read_cloud;
use ffdkit_rsffd::project::{Parameters, Project};
use ffdkit_synth::boat::{BoatOptions, synth_boat};

#[test]
fn a_written_boat_parses_back_to_the_same_project() {
    let boat = synth_boat(&BoatOptions {
        planks: 6,
        length: 12.0,
        points_per_plank: 300,
        ..BoatOptions::default()
    })
    .unwrap();
    let tmp = tempfile::tempdir().unwrap();
    // A folder name that needs quoting in TOML would not matter: paths are relative.
    let dir = tmp.path().join("a \"boat\"");
    boat.write(&dir).unwrap();
    let project = Project::load(dir.join("project.toml")).unwrap();

    assert_eq!(project.parameters, Parameters::default());
    assert_eq!(project.components.len(), boat.planks.len());
    for (c, p) in project.components.iter().zip(&boat.planks) {
        assert_eq!(c.name, p.name);
        let cloud = read_cloud(&c.points).unwrap();
        assert_eq!(cloud.positions.len(), p.scanned.len(), "{}", c.name);
        let truth = read_cloud(&dir.join("truth").join(format!("{}.ply", p.name))).unwrap();
        assert_eq!(truth.positions.len(), p.truth.len(), "{}", c.name);
        for (read, made) in [(&cloud.positions, &p.scanned), (&truth.positions, &p.truth)] {
            let worst = read
                .iter()
                .zip(made)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max);
            assert!(worst < 1e-5, "{}: a point moved by {worst}", c.name);
        }
    }
    let fixed: Vec<bool> = project.groups.iter().map(|g| g.fixed).collect();
    assert_eq!(fixed.iter().filter(|&&f| f).count(), 1, "one fixed group");
    let p01 = project.component_index("p01").unwrap();
    assert!(
        project
            .groups
            .iter()
            .any(|g| g.fixed && g.members.contains(&p01))
    );

    assert_eq!(project.correspondences.len(), boat.correspondences.len());
    for (c, b) in project.correspondences.iter().zip(&boat.correspondences) {
        assert_eq!((c.a, c.b), (b.a, b.b));
        assert_eq!(c.pairs.len(), b.pairs.len());
        for ((pa, pb), (qa, qb)) in c.pairs.iter().zip(&b.pairs) {
            // Written with Rust's shortest round-trip formatting: read back exactly.
            assert_eq!((pa, pb), (qa, qb));
        }
    }
}
