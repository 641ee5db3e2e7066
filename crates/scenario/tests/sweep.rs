//! Sweep files expand into numbered points: grids (product or zip of lists, linspace, logspace)
//! and seeded designs (random, Latin hypercube: every stratum of every range exactly once).

use std::path::Path;

use scenario::sweep::{Sweep, SweepSpec};

fn expand(body: &str) -> Sweep {
    let dir = std::env::temp_dir().join(format!("testbed-sweep-unit-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("s{}.toml", body.len()));
    let text = format!("name = \"s\"\ndescription = \"d\"\nscenario = \"x\"\n{body}");
    std::fs::write(&path, &text).unwrap();
    let (spec, text) = SweepSpec::from_file(&path).unwrap();
    Sweep::new(spec, text, Path::new(&path), &["a".into(), "b".into()]).unwrap()
}

fn floats(s: &Sweep, axis: usize) -> Vec<f64> {
    s.points
        .iter()
        .map(|p| p.values[axis].1.as_float().unwrap())
        .collect()
}

#[test]
fn grids_number_variant_by_variant_with_the_last_axis_fastest() {
    let s = expand(
        "[[axes]]\nkey = \"p\"\nlinspace = { start = 0.0, stop = 1.0, num = 3 }\n\
         [[axes]]\nkey = \"q\"\nlogspace = { start = 1e2, stop = 1e4, num = 3 }\n",
    );
    assert_eq!(s.keys, ["p", "q"]);
    assert_eq!(s.points.len(), 2 * 9);
    assert_eq!(s.points[10].variant, "b");
    assert_eq!(
        &floats(&s, 0)[..9],
        [0.0, 0.0, 0.0, 0.5, 0.5, 0.5, 1.0, 1.0, 1.0]
    );
    let q = floats(&s, 1);
    for (k, want) in [1e2, 1e3, 1e4].iter().enumerate() {
        assert!((q[k] - want).abs() < 1e-9 * want, "{} vs {want}", q[k]);
    }
    assert!(s.points.iter().enumerate().all(|(i, p)| p.index == i));
    // The overrides are `key=value` in TOML syntax.
    assert_eq!(
        s.points[4].overrides(),
        [
            "p=0.5".to_string(),
            format!("q={}", toml::Value::Float(q[4]))
        ]
    );
    let z = expand(
        "variants = [\"a\"]\ncombine = \"zip\"\n[[axes]]\nkey = \"p\"\nvalues = [1.0, 2.0]\n\
         [[axes]]\nkey = \"q\"\nvalues = [3.0, 4.0]\n",
    );
    assert_eq!(
        (floats(&z, 0), floats(&z, 1)),
        (vec![1.0, 2.0], vec![3.0, 4.0])
    );
}

#[test]
fn a_latin_hypercube_puts_one_point_in_every_stratum_and_follows_its_seed() {
    let body = |seed: u64| {
        format!(
            "variants = [\"a\"]\n[design]\nkind = \"latin_hypercube\"\npoints = 10\nseed = {seed}\n\
             ranges = [{{ key = \"p\", min = -1.0, max = 1.0 }}, {{ key = \"q\", min = 0.0, max = 5.0 }}]\n"
        )
    };
    let s = expand(&body(7));
    assert_eq!(s.points.len(), 10);
    for (axis, (lo, hi)) in [(-1.0, 1.0), (0.0, 5.0)].into_iter().enumerate() {
        let mut strata: Vec<usize> = floats(&s, axis)
            .iter()
            .map(|x| ((x - lo) / (hi - lo) * 10.0).floor() as usize)
            .collect();
        strata.sort();
        assert_eq!(strata, (0..10).collect::<Vec<_>>(), "axis {axis}");
    }
    assert_eq!(
        expand(&body(7)).points,
        s.points,
        "the same seed, the same points"
    );
    assert_ne!(expand(&body(8)).points, s.points);
    let r = expand(&body(7).replace("latin_hypercube", "random"));
    assert!(floats(&r, 1).iter().all(|x| (0.0..5.0).contains(x)));
}
