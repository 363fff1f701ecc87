//! The `psmesh` command-line program, run as a separate process: exit status,
//! messages, the `--json` summary, the files it writes (every format, several
//! at once), `check`, `info`, option ranges, and signals while writing.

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
fn output_name_with_an_unknown_extension_is_exit_2_before_meshing() {
    let dir = TempDir::new("extension");
    let output_path = dir.file("square.obj");
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&output_path)]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(2), "stderr: {stderr}");
    assert!(
        stderr.contains(".vtu") && stderr.contains(".msh"),
        "stderr: {stderr}"
    );
    assert!(stderr.contains("square.obj"), "stderr: {stderr}");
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

/// The shared cases, every `*.json` of the shared folder.
fn shared_cases() -> Vec<PathBuf> {
    let dir = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/geometries"));
    let mut cases: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("shared geometries")
        .map(|e| e.expect("dir entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "json"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 8, "{cases:?}");
    cases
}

#[test]
fn write_into_a_missing_folder_is_exit_1_naming_the_path_and_leaves_no_file() {
    let dir = TempDir::new("missing-folder");
    let good = dir.file("square.msh");
    let bad = dir.file("absent/square.vtu");
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&good), "-o", path_str(&bad)]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.contains(path_str(&bad)),
        "stderr names the path: {stderr}"
    );
    assert!(run.stdout.is_empty());
    assert!(dir.entries().is_empty(), "files: {:?}", dir.entries());
}

#[test]
fn write_that_the_os_refuses_is_exit_1_with_the_reason() {
    let dir = TempDir::new("read-only");
    // A directory where the file should be: the rename onto it fails.
    std::fs::create_dir(dir.file("taken.vtu")).unwrap();
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&dir.file("taken.vtu"))]);
    let stderr = text(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "stderr: {stderr}");
    assert!(
        stderr.contains("taken.vtu") && stderr.contains("cannot write"),
        "{stderr}"
    );
    assert_eq!(
        dir.entries(),
        vec!["taken.vtu".to_owned()],
        "no temporary file left"
    );
}

#[test]
fn several_outputs_in_every_format_and_info_reads_them_back() {
    let dir = TempDir::new("formats");
    let names = ["m.vtu", "m.msh", "m.node", "m.disv", "m.svg"];
    let mut args = vec!["mesh".to_owned(), SQUARE.to_owned(), "--json".to_owned()];
    for name in names {
        args.extend(["-o".to_owned(), path_str(&dir.file(name)).to_owned()]);
    }
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let run = psmesh(&argv);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(
        summary["outputs"].as_array().map(Vec::len),
        Some(names.len())
    );
    assert_eq!(
        dir.entries(),
        ["m.disv", "m.ele", "m.msh", "m.neigh", "m.node", "m.poly", "m.svg", "m.vtu"]
    );
    assert!(std::fs::read_to_string(dir.file("m.disv"))
        .unwrap()
        .contains("BEGIN CELL2D"));
    assert!(std::fs::read_to_string(dir.file("m.svg"))
        .unwrap()
        .starts_with("<svg"));
    for name in ["m.vtu", "m.msh", "m.node"] {
        let info = psmesh(&["info", path_str(&dir.file(name)), "--json"]);
        assert!(info.status.success(), "{name}: {}", text(&info.stderr));
        let info: serde_json::Value = serde_json::from_slice(&info.stdout).unwrap();
        assert_eq!(info["nodes"], summary["nodes"], "{name}");
        assert_eq!(info["triangles"], summary["triangles"], "{name}");
        assert_eq!(
            info["domains"],
            serde_json::json!([[1, summary["triangles"]]]),
            "{name}"
        );
        let area = info["quality"]["total_area"].as_f64().unwrap();
        assert!((area - 1.0).abs() < 1e-12, "{name}: area {area}");
        assert_eq!(
            info["quality"]["min_angle_deg"], summary["quality"]["min_angle_deg"],
            "{name}: the same triangles give the same quality"
        );
        let human = psmesh(&["info", path_str(&dir.file(name))]);
        assert!(text(&human.stdout).contains("triangles"), "{name}");
    }
}

#[test]
fn info_on_a_missing_or_malformed_file() {
    let dir = TempDir::new("info-bad");
    let run = psmesh(&["info", path_str(&dir.file("none.vtu"))]);
    assert_eq!(run.status.code(), Some(1), "{}", text(&run.stderr));
    assert!(text(&run.stderr).contains("none.vtu"));
    let bad = dir.write(
        "bad.msh",
        "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2",
    );
    let run = psmesh(&["info", path_str(&bad)]);
    assert_eq!(run.status.code(), Some(2), "{}", text(&run.stderr));
    assert!(
        text(&run.stderr).contains("bad.msh"),
        "{}",
        text(&run.stderr)
    );
}

#[test]
fn format_flag_overrides_the_extension() {
    let dir = TempDir::new("format-flag");
    let path = dir.file("mesh.txt");
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&path), "--format", "msh22"]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    assert!(std::fs::read_to_string(&path)
        .unwrap()
        .starts_with("$MeshFormat\n2.2 0 8\n"));
    let voronoi = dir.file("dual.disv");
    let run = psmesh(&[
        "mesh",
        SQUARE,
        "-o",
        path_str(&voronoi),
        "--voronoi",
        "--json",
    ]);
    assert!(run.status.success());
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    let text = std::fs::read_to_string(&voronoi).unwrap();
    assert!(
        text.contains(&format!("NCPL {}\n", summary["nodes"])),
        "one cell per node"
    );
}

#[test]
fn disv_layers_and_idomain_reach_the_file() {
    let dir = TempDir::new("disv-layers");
    let nested = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/geometries/nested_three.json"
    );
    let path = dir.file("layers.disv");
    let run = psmesh(&[
        "mesh",
        nested,
        "-o",
        path_str(&path),
        "--voronoi",
        "--layers",
        "3",
        "--top",
        "0",
        "--botm",
        "-10,-15,-25.5",
        "--idomain",
        "2,3",
    ]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    let disv = std::fs::read_to_string(&path).unwrap();
    assert!(disv.contains("NLAY 3\n"), "{disv:.400}");
    assert!(disv.contains("BOTM LAYERED\n    CONSTANT -10\n    CONSTANT -15\n    CONSTANT -25.5\n"));
    assert_eq!(
        disv.matches("    INTERNAL\n").count(),
        3,
        "IDOMAIN per layer"
    );
    let idomain = &disv[disv.find("IDOMAIN LAYERED").unwrap()..disv.find("END GRIDDATA").unwrap()];
    assert!(
        idomain.contains(" 0") && idomain.contains(" 1"),
        "domain 1 inactive, 2 and 3 active"
    );

    // Domain 2's own elevations: TOP and BOTM per cell, domain 2's cells lower.
    let run = psmesh(&[
        "mesh",
        nested,
        "-o",
        path_str(&path),
        "--voronoi",
        "--top",
        "0",
        "--botm",
        "-10,-15,-25.5",
        "--top",
        "2:-3",
        "--botm",
        "2:-13,-18,-28.5",
    ]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    let disv = std::fs::read_to_string(&path).unwrap();
    assert!(disv.contains("NLAY 3\n"), "{disv:.400}");
    assert!(disv.contains("  TOP\n    INTERNAL\n"), "{disv:.400}");
    let top = &disv[disv.find("  TOP\n").unwrap()..disv.find("  BOTM").unwrap()];
    assert!(top.contains(" 0 ") && top.contains(" -3 "), "{top:.400}");
    let botm = &disv[disv.find("  BOTM").unwrap()..disv.find("END GRIDDATA").unwrap()];
    assert!(
        botm.contains(" -28.5") && botm.contains(" -25.5") && !botm.contains("CONSTANT"),
        "{botm:.400}"
    );

    // One --botm per layer; an unknown domain; rising bottoms: exit 2, naming the option.
    for (args, named) in [
        (vec!["--layers", "2", "--botm", "-1"], "--layers 2"),
        (vec!["--idomain", "9"], "active domain 9"),
        (vec!["--botm", "-1,0"], "layer 2"),
        (vec!["--botm", "2:-1,-2"], "domain 2 give 2 layer bottom(s)"),
        (vec!["--top", "2:-5"], "layer 1 bottom 0 of domain 2"),
        (vec!["--top", "2:1", "--top", "2:3"], "--top 2:3"),
        (vec!["--botm", "x:-1"], "--botm x:-1"),
        (vec!["--botm", "7:-1"], "domain 7, which is no domain"),
    ] {
        let mut all = vec!["mesh", nested, "-o", path_str(&path)];
        all.extend(args);
        let run = psmesh(&all);
        assert_eq!(run.status.code(), Some(2), "{all:?}: {}", text(&run.stderr));
        assert!(
            text(&run.stderr).contains(named),
            "{all:?}: {}",
            text(&run.stderr)
        );
    }
}

#[test]
fn check_prints_what_each_shared_case_holds() {
    for case in shared_cases() {
        let run = psmesh(&["check", path_str(&case), "--json"]);
        assert!(
            run.status.success(),
            "{}: {}",
            case.display(),
            text(&run.stderr)
        );
        let found: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        let geometry: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&case).unwrap()).unwrap();
        let domains = geometry["domains"].as_array().unwrap();
        assert_eq!(
            found["domains"].as_array().unwrap().len(),
            domains.len(),
            "{case:?}"
        );
        for (d, domain) in domains.iter().enumerate() {
            assert_eq!(found["domains"][d]["id"], domain["id"]);
            assert_eq!(
                found["domains"][d]["rings"].as_array().unwrap().len(),
                domain["rings"].as_array().unwrap().len()
            );
        }
        let embedded_points = geometry["embedded"]["points"]
            .as_array()
            .map_or(0, Vec::len);
        assert_eq!(
            found["embedded_points"].as_u64(),
            Some(embedded_points as u64)
        );
        let human = psmesh(&["check", path_str(&case)]);
        let stdout = text(&human.stdout);
        for label in [
            "is valid",
            "domains",
            "shared by two domains",
            "corner points",
            "about",
        ] {
            assert!(
                stdout.contains(label),
                "{case:?}: no {label:?} in\n{stdout}"
            );
        }
    }
}

#[test]
fn check_counts_shared_edges_and_estimates_the_triangles() {
    let nested = Path::new(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../shared/geometries/nested_three.json"
    ));
    let run = psmesh(&["check", path_str(nested), "--json"]);
    let found: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert!(found["shared_edges"].as_u64().unwrap() > 0, "{found}");
    let expected = found["expected_triangles"].as_f64().unwrap();
    let meshed = psmesh(&["mesh", path_str(nested), "--json"]);
    let summary: serde_json::Value = serde_json::from_slice(&meshed.stdout).unwrap();
    let actual = summary["triangles"].as_f64().unwrap();
    let ratio = actual / expected;
    println!("nested_three: expected about {expected}, meshed {actual}");
    assert!(
        (0.5..2.0).contains(&ratio),
        "estimate {expected}, mesh {actual}"
    );
    let area = found["total_area"].as_f64().unwrap();
    assert!((area - summary["quality"]["total_area"].as_f64().unwrap()).abs() < 1e-9 * area);
}

#[test]
fn check_on_an_invalid_geometry_is_exit_2_naming_the_rule() {
    let dir = TempDir::new("check-invalid");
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
    let input = dir.write("bowtie.json", &bowtie);
    let run = psmesh(&["check", path_str(&input)]);
    let stderr = text(&run.stderr).to_lowercase();
    assert_eq!(run.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("ring") && (stderr.contains("cross") || stderr.contains("intersect")),
        "{stderr}"
    );
    assert!(run.stdout.is_empty());
}

#[test]
fn negative_and_huge_option_values_are_reported_readably() {
    let cases: &[(&[&str], &str)] = &[
        (&["--smooth", "-1"], "--smooth -1"),
        (&["--spacing-factor", "-1"], "--spacing-factor -1"),
        (&["--alpha", "1e308"], "--alpha 1e+308"),
        (&["--spacing-factor", "-1e300"], "--spacing-factor -1e+300"),
        (&["--smooth", "99999999999"], "--smooth 99999999999"),
        (&["--index-base", "2"], "--index-base 2"),
        (&["--top", "0", "--botm", "5"], "bottom"),
    ];
    for &(flags, expected) in cases {
        let mut args = vec!["mesh", SQUARE];
        args.extend_from_slice(flags);
        let run = psmesh(&args);
        let stderr = text(&run.stderr);
        assert_eq!(run.status.code(), Some(2), "{flags:?}: {stderr}");
        assert!(stderr.contains(expected), "{flags:?}: {stderr}");
        assert!(
            !stderr.contains("unexpected argument"),
            "{flags:?}: {stderr}"
        );
        assert!(stderr.len() < 200, "{flags:?}: {stderr}");
    }
    // A huge factor that is valid prints %g-style in the summary.
    let run = psmesh(&["mesh", SQUARE, "--spacing-factor", "1e200"]);
    let stdout = text(&run.stdout);
    assert!(run.status.success(), "{}", text(&run.stderr));
    assert!(stdout.contains("spacing factor 1e+200"), "{stdout}");
    assert!(stdout.lines().all(|l| l.len() < 200), "{stdout}");
}

#[test]
fn a_successful_run_prints_nothing_on_stderr_without_a_terminal() {
    let dir = TempDir::new("quiet");
    let run = psmesh(&["mesh", SQUARE, "-o", path_str(&dir.file("q.vtu"))]);
    assert!(run.status.success());
    assert!(run.stderr.is_empty(), "stderr: {}", text(&run.stderr));
}

/// Meshes a large case, waits until a temporary output file appears, sends
/// `signal` and checks the exit status and that no temporary file is left.
fn signal_while_writing(signal: i32, expected_status: i32, name: &str) {
    let dir = TempDir::new(name);
    let mut child = Command::new(PSMESH)
        .args([
            "mesh",
            SQUARE,
            "--spacing-factor",
            "0.04",
            "--vtu-encoding",
            "ascii",
            "--quality-arrays",
            "-o",
            path_str(&dir.file("a.vtu")),
            "-o",
            path_str(&dir.file("b.svg")),
            "-o",
            path_str(&dir.file("c.msh")),
            "-o",
            path_str(&dir.file("d.vtu")),
        ])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("run psmesh");
    let started = std::time::Instant::now();
    let mut sent = false;
    while started.elapsed() < std::time::Duration::from_secs(120) {
        if child.try_wait().expect("wait").is_some() {
            break;
        }
        if dir.entries().iter().any(|n| n.starts_with('.')) {
            // SAFETY: kill(2) on our own child's pid.
            unsafe { libc::kill(child.id() as i32, signal) };
            sent = true;
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    let output = child.wait_with_output().expect("wait for psmesh");
    assert!(sent, "psmesh finished before a temporary file was seen");
    let stderr = text(&output.stderr);
    assert_eq!(
        output.status.code(),
        Some(expected_status),
        "stderr: {stderr}"
    );
    assert!(
        stderr.contains("temporary file was removed"),
        "stderr: {stderr}"
    );
    let left: Vec<String> = dir
        .entries()
        .into_iter()
        .filter(|n| n.starts_with('.'))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn sigterm_while_writing_removes_the_temporary_file_exit_143() {
    signal_while_writing(libc::SIGTERM, 143, "sigterm");
}

#[test]
fn sigint_while_writing_removes_the_temporary_file_exit_130() {
    signal_while_writing(libc::SIGINT, 130, "sigint");
}

#[test]
fn boundary_and_curve_flags_reach_the_mesher() {
    let equidistributed = json_run(&[]);
    let halving = json_run(&["--boundary", "halving"]);
    // square.json: side 1, spacing 0.05. Equidistribution gives 20 pieces a
    // side (19 points), halving 16 (15 points).
    assert_eq!(count(&equidistributed, "boundary_points"), 4 * 19);
    assert_eq!(count(&halving, "boundary_points"), 4 * 15);
    assert_eq!(
        equidistributed["options"]["boundary_method"],
        "equidistributed"
    );
    assert_eq!(halving["options"]["boundary_method"], "halving");
    let degree = json_run(&["--spline-degree", "5", "--min-points-per-turn", "40"]);
    assert_eq!(degree["options"]["spline_degree"], 5);
    assert_eq!(degree["options"]["min_points_per_turn"], 40.0);
    for (flag, value) in [
        ("--spline-degree", "0"),
        ("--spline-degree", "-3"),
        ("--min-points-per-turn", "-1"),
    ] {
        let run = psmesh(&["mesh", SQUARE, flag, value]);
        assert_eq!(
            run.status.code(),
            Some(2),
            "{flag} {value}: {}",
            text(&run.stderr)
        );
        assert!(
            text(&run.stderr).contains(flag),
            "{flag}: {}",
            text(&run.stderr)
        );
    }
}

#[test]
fn every_shared_case_with_curves_meshes_and_reads_back() {
    let dir = TempDir::new("curves");
    for case in [
        "disk",
        "flange",
        "curved_two_domains",
        "nine_domains",
        "aquifer_utm",
    ] {
        let input = format!(
            "{}/../shared/geometries/{case}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let output = dir.file(&format!("{case}.vtu"));
        let run = psmesh(&["mesh", &input, "-o", path_str(&output), "--json"]);
        assert!(run.status.success(), "{case}: {}", text(&run.stderr));
        let summary: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
        assert!(count(&summary, "curved_segments") >= 1, "{case}");
        let read = psmesh::export::read_vtu_file(&output).unwrap();
        let mesh = psmesh::generate(
            &psmesh::Geometry::from_json_file(input.as_ref()).unwrap(),
            &psmesh::Options::default(),
        )
        .unwrap();
        assert_eq!(read.nodes, mesh.nodes, "{case}");
        assert_eq!(read.triangles, mesh.triangles, "{case}");
        assert_eq!(count(&summary, "triangles") as usize, mesh.triangles.len());
    }
}

#[test]
fn threads_and_domains_flags_reach_the_mesher() {
    let nine = format!(
        "{}/../shared/geometries/nine_domains.json",
        env!("CARGO_MANIFEST_DIR")
    );
    let run = |extra: &[&str]| -> serde_json::Value {
        let mut args = vec!["mesh", nine.as_str(), "--json"];
        args.extend_from_slice(extra);
        let out = psmesh(&args);
        assert!(out.status.success(), "{extra:?}: {}", text(&out.stderr));
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let whole = run(&["--threads", "1"]);
    let parallel = run(&["--threads", "2"]);
    assert_eq!(whole["triangles"], parallel["triangles"]);
    assert_eq!(parallel["options"]["threads"], 2);
    let subset = run(&["--domains", "1,5"]);
    assert!(count(&subset, "triangles") < count(&whole, "triangles"));
    assert_eq!(subset["options"]["domains"], serde_json::json!([1, 5]));
    for (flag, value) in [
        ("--threads", "-1"),
        ("--threads", "5000"),
        ("--domains", "42"),
    ] {
        let out = psmesh(&["mesh", nine.as_str(), flag, value]);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{flag} {value}: {}",
            text(&out.stderr)
        );
        assert!(
            text(&out.stderr).contains(flag.trim_start_matches('-')),
            "{}",
            text(&out.stderr)
        );
    }
}

#[test]
fn drawn_topology_is_repaired_and_counted_in_the_json_summary() {
    let dir = TempDir::new("drawn-topology");
    let geometry = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/drawn_topology.json"
    );
    let output = dir.file("drawn.vtu");
    let run = psmesh(&["mesh", geometry, "--json", "-o", path_str(&output)]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    let summary: serde_json::Value = serde_json::from_slice(&run.stdout).expect("one JSON object");
    // The T-junction at (4, 4) and the well on the interface x = 4.
    assert_eq!(count(&summary, "ring_splits"), 2, "{summary}");
    // The river across the interface, the one leaving through x = 8, and
    // the two rivers crossing each other.
    assert_eq!(count(&summary, "crossing_nodes"), 3, "{summary}");
    // The leaving river's piece beyond x = 8.
    assert_eq!(count(&summary, "clipped_pieces"), 1, "{summary}");
    assert_eq!(count(&summary, "line_splits"), 0, "{summary}");
    let mesh = read_vtu_file(&output).expect("the VTU reads back");
    let points: Vec<[f64; 2]> = mesh.nodes.clone();
    assert!(points.contains(&[4.0, 4.0]) && points.contains(&[4.0, 1.5]));
    assert!(
        points.iter().all(|p| p[0] <= 8.0),
        "nothing of the clipped piece is meshed"
    );
    // The clipped river ends on the boundary x = 8, at its height there.
    let y = 6.0 + 0.5 * 2.0 / 4.0;
    assert!(points.contains(&[8.0, y]), "a node at (8, {y})");
    // The human summary names the repairs.
    let run = psmesh(&["mesh", geometry]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    assert!(
        text(&run.stdout)
            .contains("topology         0 line splits, 2 ring edge splits, 3 crossing nodes, 1 clipped pieces"),
        "{}",
        text(&run.stdout)
    );
}

#[test]
fn check_reports_the_repairs_of_drawn_topology() {
    let geometry = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/data/drawn_topology.json"
    );
    let run = psmesh(&["check", geometry, "--json"]);
    assert!(run.status.success(), "stderr: {}", text(&run.stderr));
    let found: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    for (key, expected) in [
        ("line_splits", 0),
        ("ring_splits", 2),
        ("crossing_nodes", 3),
        ("clipped_pieces", 1),
        ("embedded_lines", 4),
    ] {
        assert_eq!(count(&found, key), expected, "{key} in {found}");
    }
    let human = psmesh(&["check", geometry]);
    assert!(
        text(&human.stdout).contains("repaired         0 line splits, 2 ring edge splits, 3 crossing nodes, 1 clipped pieces"),
        "{}",
        text(&human.stdout)
    );
}

#[test]
fn a_ring_touching_itself_is_exit_2_saying_it_touches() {
    let dir = TempDir::new("ring-touches");
    // Point 3 = (2, 0) of the ring lies on its own edge 0.
    let geometry = one_ring_geometry(
        &[
            [0.0, 0.0, 0.5],
            [4.0, 0.0, 0.5],
            [4.0, 4.0, 0.5],
            [2.0, 0.0, 0.5],
            [0.0, 4.0, 0.5],
        ],
        &[0, 1, 2, 3, 4],
    );
    let message = expect_invalid(&dir, &geometry);
    assert!(
        message.contains("domain 7, ring 0: edge 0 touches edge 3"),
        "{message}"
    );
}
