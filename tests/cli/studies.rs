//! `vib map` and `vib sample` end to end: the JSON shapes of §3.10/§4.1,
//! the same output on one thread and on two (the map's rows and the
//! samples' generators do not depend on scheduling), shards merged equal to
//! one run within 1e-12 relative, the plots' legends outside the data, and
//! the usage errors.

use crate::common::{example, run_vib, scratch_file, vib};

use serde_json::Value;

fn path(name: &str) -> String {
    example(name).display().to_string()
}

/// stdout of vib with `args` on `threads` rayon threads.
fn on_threads(threads: &str, args: &[&str]) -> String {
    let output = vib()
        .env("RAYON_NUM_THREADS", threads)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("vib did not run: {e}"));
    assert!(
        output.status.success(),
        "vib {args:?}: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8_lossy(&output.stdout).into_owned()
}

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}): {text}"))
}

fn keys(value: &Value) -> Vec<String> {
    value
        .as_object()
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default()
}

#[test]
fn map_json_has_the_shape_of_the_spec_and_one_label_per_grid_point() {
    let file = path("ziegler_damped.vib");
    let out = on_threads(
        "2",
        &[
            "map",
            &file,
            "--param",
            "P=0:3:0.5",
            "--param",
            "c=0:0.4:0.1",
            "--json",
        ],
    );
    let value = json(&out);
    assert_eq!(
        keys(&value),
        ["parameters", "axes", "labels", "boundaries", "notes"]
    );
    assert_eq!(value["parameters"], serde_json::json!(["P", "c"]));
    let labels = value["labels"].as_array().unwrap();
    assert_eq!(labels.len(), 7);
    assert!(labels.iter().all(|row| row.as_array().unwrap().len() == 5));
    let boundary = &value["boundaries"][0];
    assert_eq!(keys(boundary), ["from", "to", "condition", "points"]);
    assert!(
        value["notes"][0]
            .as_str()
            .unwrap()
            .contains("destabilisation paradox")
    );
}

#[test]
fn map_is_the_same_on_one_thread_and_on_two() {
    let file = path("cart_pendulum_pd.vib");
    let args = [
        "map",
        &file,
        "--param",
        "kp=0:4:0.5",
        "--param",
        "kd=0:1:0.125",
        "--json",
    ];
    assert_eq!(on_threads("1", &args), on_threads("2", &args));
}

#[test]
fn sample_is_the_same_for_a_seed_on_one_thread_and_on_two() {
    let file = path("machine_mounts.vib");
    let args = [
        "sample",
        &file,
        "--dist",
        "k1=normal(80, 8)",
        "--dist",
        "m=uniform(110, 130)",
        "-n",
        "300",
        "--seed",
        "5",
        "--shard",
        "1/1",
        "--json",
    ];
    let one = on_threads("1", &args);
    assert_eq!(one, on_threads("2", &args));
    // Another seed draws other samples.
    let mut other = args;
    other[9] = "6";
    assert_ne!(one, on_threads("2", &other));
}

/// Every number of `a` and `b` agrees within `tolerance` relative, and the
/// structure is the same.
fn assert_close(a: &Value, b: &Value, tolerance: f64, at: &str) {
    match (a, b) {
        (Value::Number(x), Value::Number(y)) => {
            let (x, y) = (x.as_f64().unwrap(), y.as_f64().unwrap());
            assert!(
                (x - y).abs() <= tolerance * x.abs().max(y.abs()),
                "{at}: {x} against {y}"
            );
        }
        (Value::Object(x), Value::Object(y)) => {
            assert_eq!(keys(a), keys(b), "{at}");
            for (k, v) in x {
                assert_close(v, &y[k], tolerance, &format!("{at}.{k}"));
            }
        }
        (Value::Array(x), Value::Array(y)) => {
            assert_eq!(x.len(), y.len(), "{at}");
            for (i, (v, w)) in x.iter().zip(y).enumerate() {
                assert_close(v, w, tolerance, &format!("{at}[{i}]"));
            }
        }
        _ => assert_eq!(a, b, "{at}"),
    }
}

#[test]
fn shards_merged_give_the_one_run_result() {
    let file = path("machine_mounts.vib");
    let base = [
        "sample",
        file.as_str(),
        "--dist",
        "k1=normal(80, 8)",
        "--dist",
        "k2=normal(60, 6)",
        "--dist",
        "c1=lognormal(400, 80)",
        "-n",
        "500",
        "--seed",
        "3",
        "--json",
    ];
    let whole = json(&on_threads("2", &base));
    let mut files = Vec::new();
    for shard in ["2/3", "1/3", "3/3"] {
        let mut args: Vec<&str> = base.to_vec();
        args.extend(["--shard", shard]);
        let out = on_threads("2", &args);
        let name = format!("shard{}.json", &shard[..1]);
        files.push(scratch_file("merge", &name, &out).display().to_string());
    }
    let mut merge_args = vec!["sample", "--json", "--merge"];
    merge_args.extend(files.iter().map(String::as_str));
    let merged = json(&on_threads("2", &merge_args));
    assert_close(&whole, &merged, 1e-12, "merged");
    assert_eq!(keys(&whole), ["n", "seed", "modes", "labels"]);
    // A shard missing is an error naming the first missing sample.
    let (status, _, stderr) = run_vib(&["sample", "--merge", &files[0], &files[1]]);
    assert_eq!(status, 1);
    assert!(stderr.contains("missing"), "{stderr}");
}

#[test]
fn plots_put_the_legend_outside_the_data() {
    let file = path("jeffcott_rotor.vib");
    let svg = scratch_file("map-plot", "map.svg", "");
    let svg_text = svg.display().to_string();
    let (status, _, stderr) = run_vib(&[
        "map",
        &file,
        "--param",
        "W=0:30:2",
        "--param",
        "ci=0.5:2:0.25",
        "--plot",
        &svg_text,
    ]);
    assert_eq!(status, 0, "{stderr}");
    let text = std::fs::read_to_string(&svg).unwrap();
    let area = text
        .lines()
        .find(|l| l.contains("class=\"plot-area\""))
        .expect("the data area");
    let attribute = |line: &str, name: &str| -> f64 {
        let start = line.find(&format!(" {name}=\"")).unwrap() + name.len() + 3;
        let rest = &line[start..];
        rest[..rest.find('"').unwrap()].parse().unwrap()
    };
    let right = attribute(area, "x") + attribute(area, "width");
    let legend = text
        .lines()
        .find(|l| l.contains(">asymptotically_stable<"))
        .expect("the legend");
    assert!(attribute(legend, "x") > right, "legend inside the data");
    assert!(text.contains("class=\"boundary\""));
}

#[test]
fn usage_errors_exit_with_status_2() {
    let file = path("ziegler_damped.vib");
    let cases: [&[&str]; 5] = [
        &["map", &file, "--param", "P=0:1:0.5"],
        &["map", &file, "--param", "P=0:1:0.5", "--param", "Q=0:1:0.5"],
        &[
            "map",
            &file,
            "--param",
            "P=0:1:0.5",
            "--param",
            "c=0:1:0.5",
            "--plot",
            "x.png",
        ],
        &["sample", &file, "--dist", "k=normal(1, -1)"],
        &["sample", &file, "--dist", "kk=normal(1, 0.1)"],
    ];
    for args in cases {
        let (status, _, stderr) = run_vib(args);
        assert_eq!(status, 2, "{args:?}: {stderr}");
    }
    let (_, _, stderr) = run_vib(&["sample", &file, "--dist", "kk=normal(1, 0.1)"]);
    assert!(stderr.contains("did you mean 'k'"), "{stderr}");
}
