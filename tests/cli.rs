//! The `psmesh` command-line program, run as a separate process: exit status,
//! messages, the `--json` summary and the `.vtu` file it writes.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::DVec2;
use psmesh::export::read_vtu_file;
use psmesh::predicates::{orient2d, Orientation};

const PSMESH: &str = env!("CARGO_BIN_EXE_psmesh");
const SQUARE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../shared/geometries/square.json"
);

/// A fresh directory under the system temp dir, removed when dropped.
struct TempDir(PathBuf);

impl TempDir {
    fn new(test: &str) -> Self {
        let path = std::env::temp_dir().join(format!("psmesh-cli-{}-{test}", std::process::id()));
        let _ = std::fs::remove_dir_all(&path);
        std::fs::create_dir_all(&path).expect("create temp dir");
        TempDir(path)
    }

    fn file(&self, name: &str) -> PathBuf {
        self.0.join(name)
    }

    fn write(&self, name: &str, text: &str) -> PathBuf {
        let path = self.file(name);
        std::fs::write(&path, text).expect("write test file");
        path
    }

    fn entries(&self) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(&self.0)
            .expect("list temp dir")
            .map(|e| {
                e.expect("dir entry")
                    .file_name()
                    .to_string_lossy()
                    .into_owned()
            })
            .collect();
        names.sort();
        names
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn psmesh(args: &[&str]) -> Output {
    Command::new(PSMESH)
        .args(args)
        .output()
        .expect("run psmesh")
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

fn path_str(path: &Path) -> &str {
    path.to_str().expect("temp paths are UTF-8")
}

/// One domain (id 7) whose single ring is given by `points`.
fn one_ring_geometry(points: &[[f64; 3]], ring: &[u32]) -> String {
    serde_json::json!({
        "format": "psmesh-geometry",
        "version": 1,
        "name": "cli test",
        "points": points,
        "domains": [{"id": 7, "rings": [{"points": ring}]}],
    })
    .to_string()
}

/// Runs `psmesh mesh` on a bad geometry and checks exit status 2, no output
/// file, and a message on stderr. Returns the message with the geometry path
/// taken out, so the place named in it can be checked without the digits of
/// the temp dir getting in the way.
fn expect_invalid(dir: &TempDir, geometry: &str) -> String {
    let input = dir.write("bad.json", geometry);
    let output_path = dir.file("bad.vtu");
    let run = psmesh(&["mesh", path_str(&input), "-o", path_str(&output_path)]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "stderr: {stderr}");
    assert!(run.stdout.is_empty(), "stdout: {}", text(&run.stdout));
    assert!(
        !output_path.exists(),
        "an output file was written for invalid input"
    );
    assert_eq!(
        dir.entries(),
        vec!["bad.json".to_owned()],
        "files left behind"
    );
    assert!(stderr.starts_with("psmesh: "), "stderr: {stderr}");
    stderr.replace(path_str(&input), "GEOMETRY").to_lowercase()
}

#[test]
fn version_prints_the_crate_version() {
    let run = psmesh(&["--version"]);
    assert!(run.status.success());
    assert_eq!(
        text(&run.stdout).trim(),
        format!("psmesh {}", env!("CARGO_PKG_VERSION"))
    );
}

#[test]
fn ring_that_crosses_itself_is_exit_2_naming_the_ring() {
    let dir = TempDir::new("bowtie");
    // Edges 2 ((3, 2) -> (1, -1)) and 3 ((1, -1) -> (0, 2)) cross edge 0 ((0, 0) -> (3, 0)).
    // The signed area is 1.5, not 0, so a zero-area check cannot catch it first.
    let bowtie = one_ring_geometry(
        &[
            [0.0, 0.0, 0.1],
            [3.0, 0.0, 0.1],
            [3.0, 2.0, 0.1],
            [1.0, -1.0, 0.1],
            [0.0, 2.0, 0.1],
        ],
        &[0, 1, 2, 3, 4],
    );
    let message = expect_invalid(&dir, &bowtie);
    assert!(
        message.contains("domain") && message.contains('7'),
        "no domain id: {message}"
    );
    assert!(message.contains("ring"), "no ring: {message}");
    assert!(
        message.contains("cross") || message.contains("intersect"),
        "no rule: {message}"
    );
}

#[test]
fn negative_spacing_is_exit_2_naming_the_point() {
    let dir = TempDir::new("negative-spacing");
    let geometry = one_ring_geometry(
        &[
            [0.0, 0.0, 0.1],
            [1.0, 0.0, 0.1],
            [1.0, 1.0, 0.1],
            [0.0, 1.0, -0.1],
        ],
        &[0, 1, 2, 3],
    );
    let message = expect_invalid(&dir, &geometry);
    assert!(message.contains("spacing"), "no rule: {message}");
    assert!(
        message.contains("point") && message.contains('3'),
        "no point index: {message}"
    );
}

#[test]
fn text_that_is_not_json_is_exit_2_naming_the_line() {
    let dir = TempDir::new("not-json");
    let message = expect_invalid(&dir, "{\n \"format\": psmesh\n}\n");
    assert!(message.contains("line 2"), "no line: {message}");
}

#[test]
fn option_out_of_range_is_exit_2_naming_the_option() {
    let dir = TempDir::new("alpha");
    let geometry = std::fs::read_to_string(SQUARE).expect("read square.json");
    let input = dir.write("square.json", &geometry);
    let output_path = dir.file("square.vtu");
    let run = psmesh(&[
        "mesh",
        path_str(&input),
        "--alpha",
        "3",
        "-o",
        path_str(&output_path),
    ]);
    assert_eq!(run.status.code(), Some(2), "stderr: {}", text(&run.stderr));
    assert!(
        text(&run.stderr).contains("alpha"),
        "stderr: {}",
        text(&run.stderr)
    );
    assert!(!output_path.exists());
}

#[test]
fn missing_geometry_file_is_exit_1() {
    let dir = TempDir::new("missing");
    let run = psmesh(&["mesh", path_str(&dir.file("nothing.json"))]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "stderr: {stderr}");
    assert!(stderr.contains("nothing.json"), "stderr: {stderr}");
}

#[test]
fn missing_output_directory_is_exit_1_before_meshing() {
    let dir = TempDir::new("no-dir");
    let output_path = dir.file("absent/square.vtu");
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&output_path)]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "stderr: {stderr}");
    assert!(stderr.contains("does not exist"), "stderr: {stderr}");
    assert!(dir.entries().is_empty());
}

#[test]
fn output_name_without_vtu_extension_is_exit_2_before_meshing() {
    let dir = TempDir::new("extension");
    let output_path = dir.file("square.msh");
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&output_path)]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.contains(".vtu"), "stderr: {stderr}");
    assert!(dir.entries().is_empty());
}

fn json_run(extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["mesh", SQUARE, "--json"];
    args.extend_from_slice(extra);
    let run = psmesh(&args);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    serde_json::from_slice(&run.stdout)
        .unwrap_or_else(|e| panic!("stdout is not one JSON object ({e}): {}", text(&run.stdout)))
}

fn count(summary: &serde_json::Value, key: &str) -> u64 {
    summary[key]
        .as_u64()
        .unwrap_or_else(|| panic!("{key} is not a count in {summary}"))
}

#[test]
fn json_summary_has_the_required_keys() {
    let summary = json_run(&[]);
    assert!(summary.is_object());
    for key in [
        "nodes",
        "triangles",
        "pseudo_points_left",
        "pseudo_points_added",
        "pseudo_points_removed",
        "lost_edges",
        "boundary_points",
        "interior_points",
        "flips",
    ] {
        count(&summary, key);
    }
    let seconds = summary["seconds_meshing"]
        .as_f64()
        .expect("seconds_meshing");
    assert!(
        seconds > 0.0 && seconds.is_finite(),
        "seconds_meshing = {seconds}"
    );
    assert_eq!(
        summary["seconds_meshing"],
        summary["seconds_stages"]["total"]
    );
    assert!(count(&summary, "triangles") > 100, "{summary}");
    assert_eq!(summary["options"]["spacing_factor"].as_f64(), Some(1.0));

    // The quality block describes the same mesh: the unit square's area, no
    // bad triangles, angles of a real triangulation.
    let quality = &summary["quality"];
    let area = quality["total_area"].as_f64().expect("quality.total_area");
    assert!((area - 1.0).abs() < 1e-9, "area {area}");
    assert_eq!(quality["degenerate_triangles"].as_u64(), Some(0));
    assert_eq!(quality["inverted_triangles"].as_u64(), Some(0));
    let min_angle = quality["min_angle_deg"]
        .as_f64()
        .expect("quality.min_angle_deg");
    let max_angle = quality["max_angle_deg"]
        .as_f64()
        .expect("quality.max_angle_deg");
    assert!(
        min_angle > 0.0 && min_angle <= 60.0,
        "min angle {min_angle}"
    );
    assert!((60.0..180.0).contains(&max_angle), "max angle {max_angle}");
    let efficiency = quality["spacing_efficiency"]
        .as_f64()
        .expect("spacing_efficiency");
    assert!(
        0.0 < efficiency && efficiency <= 1.0,
        "spacing efficiency {efficiency}"
    );
}

#[test]
fn valid_run_writes_a_vtu_that_reads_back() {
    let dir = TempDir::new("square");
    let output_path = dir.file("square.vtu");
    let summary = json_run(&["-o", path_str(&output_path)]);
    assert_eq!(
        dir.entries(),
        vec!["square.vtu".to_owned()],
        "temporary file left behind"
    );

    let mesh = read_vtu_file(&output_path).expect("psmesh's .vtu reads back");
    assert_eq!(mesh.nodes.len() as u64, count(&summary, "nodes"));
    assert_eq!(mesh.triangles.len() as u64, count(&summary, "triangles"));
    for (t, triangle) in mesh.triangles.iter().enumerate() {
        let [a, b, c] = triangle.map(|v| {
            let [x, y] = mesh.nodes[v as usize];
            DVec2::new(x, y)
        });
        assert_eq!(
            orient2d(a, b, c),
            Orientation::CounterClockwise,
            "triangle {t} {triangle:?}"
        );
    }
    assert!(
        mesh.triangle_domain.iter().all(|&d| d == 1),
        "square.json has one domain, id 1"
    );
    assert!(mesh.node_spacing.iter().all(|&s| s > 0.0 && s.is_finite()));
    // Every node is inside the unit square (z = 0 was checked by the reader).
    assert!(mesh
        .nodes
        .iter()
        .all(|&[x, y]| (0.0..=1.0).contains(&x) && (0.0..=1.0).contains(&y)));
}

#[test]
fn human_summary_names_the_counts() {
    let run = psmesh(&["mesh", SQUARE]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    let stdout = text(&run.stdout);
    for label in [
        "nodes",
        "triangles",
        "pseudo-points",
        "meshing time",
        "quality",
        "radius ratio",
    ] {
        assert!(stdout.contains(label), "no {label:?} in:\n{stdout}");
    }
    assert!(serde_json::from_str::<serde_json::Value>(&stdout).is_err());
}

#[test]
fn half_the_spacing_gives_about_four_times_the_triangles() {
    let coarse = count(&json_run(&["--spacing-factor", "1.0"]), "triangles") as f64;
    let fine = count(&json_run(&["--spacing-factor", "0.5"]), "triangles") as f64;
    let ratio = fine / coarse;
    println!("triangles: {coarse} at factor 1.0, {fine} at 0.5, ratio {ratio:.3}");
    assert!((3.0..=5.0).contains(&ratio), "ratio {ratio}");
}

#[test]
fn smooth_and_alpha_flags_reach_the_mesher() {
    let default = json_run(&[]);
    assert!(count(&default, "smoothing_moves") > 0, "{default}");
    let unsmoothed = json_run(&["--smooth", "0"]);
    assert_eq!(count(&unsmoothed, "smoothing_moves"), 0, "{unsmoothed}");
    assert_eq!(
        unsmoothed["options"]["smoothing_iterations"].as_u64(),
        Some(0)
    );

    // A smaller alpha shrinks ps' in eq. (10), so fewer centroids are
    // accepted by the direct method (the only one alpha drives).
    let direct = json_run(&["--method", "direct"]);
    let paper = json_run(&["--method", "direct", "--alpha", "0.5"]);
    assert_eq!(paper["options"]["alpha"].as_f64(), Some(0.5));
    assert!(
        count(&paper, "triangles") < count(&direct, "triangles"),
        "alpha 0.5: {} triangles, default: {}",
        count(&paper, "triangles"),
        count(&direct, "triangles")
    );
}
