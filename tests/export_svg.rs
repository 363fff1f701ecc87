//! The SVG picture: well-formed XML whose `<g id="triangles">` holds one
//! `<path>` per domain (or quality class) in which every triangle is one
//! closed subpath `Mx y l dx dy dx dy z`; the boundary and the interfaces
//! are separate thicker paths.

mod common;
mod export_support;

use std::collections::BTreeMap;

use export_support::{mesh, CASES};
use psmesh::export::{write_svg, SvgColoring};

/// The triangles of one subpath `Mx y l dx dy dx dy z`: its three corners.
fn corners(subpath: &str) -> [[i64; 2]; 3] {
    let body = subpath
        .strip_suffix('z')
        .unwrap_or_else(|| panic!("{subpath:?} is not closed"));
    let (start, relative) = body
        .split_once('l')
        .unwrap_or_else(|| panic!("{subpath:?}"));
    let numbers = |text: &str| -> Vec<i64> {
        text.replace('-', " -")
            .split_whitespace()
            .map(|w| w.parse().unwrap_or_else(|_| panic!("{w:?} in {subpath:?}")))
            .collect()
    };
    let (m, l) = (numbers(start), numbers(relative));
    assert_eq!((m.len(), l.len()), (2, 4), "{subpath:?}");
    let a = [m[0], m[1]];
    let b = [a[0] + l[0], a[1] + l[1]];
    [a, b, [b[0] + l[2], b[1] + l[3]]]
}

#[test]
fn one_closed_subpath_per_triangle_in_the_path_of_its_domain() {
    for case in CASES {
        let mesh = mesh(case);
        let mut bytes = Vec::new();
        write_svg(mesh, &mut bytes, SvgColoring::Domain).unwrap();
        let text = String::from_utf8(bytes).unwrap();
        let document = roxmltree::Document::parse(&text).expect("well-formed XML");
        let group = document
            .descendants()
            .find(|n| n.attribute("id") == Some("triangles"))
            .expect("<g id=\"triangles\">");
        let mut expected: BTreeMap<i32, usize> = BTreeMap::new();
        for &d in &mesh.triangle_domain {
            *expected.entry(d).or_default() += 1;
        }
        let mut found: BTreeMap<i32, usize> = BTreeMap::new();
        let mut total = 0;
        for path in group.children().filter(|n| n.has_tag_name("path")) {
            let title = path
                .children()
                .find(|n| n.has_tag_name("title"))
                .and_then(|t| t.text())
                .expect("each path has a title");
            // "domain 3: 1234 triangles"
            let (domain, count) = title
                .strip_prefix("domain ")
                .and_then(|t| t.split_once(": "))
                .expect("title names the domain");
            let domain: i32 = domain.parse().unwrap();
            let count: usize = count.trim_end_matches(" triangles").parse().unwrap();
            let d = path.attribute("d").expect("d attribute");
            let subpaths: Vec<&str> = d.split('M').filter(|s| !s.is_empty()).collect();
            assert_eq!(subpaths.len(), count, "{case}: domain {domain}");
            for subpath in &subpaths {
                let [a, b, c] = corners(&format!("M{subpath}")[1..]);
                // y points down in SVG, so a counter-clockwise triangle has a
                // negative cross product there (or zero, collapsed on the integer grid).
                let cross = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
                assert!(cross <= 0, "{case}: triangle {subpath:?} flipped");
            }
            total += subpaths.len();
            found.insert(domain, count);
        }
        assert_eq!(found, expected, "{case}: triangles per domain");
        assert_eq!(total, mesh.triangles.len());
        let boundary = document
            .descendants()
            .find(|n| n.attribute("id") == Some("boundary"))
            .and_then(|n| n.attribute("d"))
            .expect("boundary path");
        assert!(boundary.matches('M').count() > 10, "{case}: boundary drawn");
        if case == "nested_three.json" {
            let interfaces = document
                .descendants()
                .find(|n| n.attribute("id") == Some("interfaces"))
                .and_then(|n| n.attribute("d"))
                .expect("interfaces path");
            assert!(
                interfaces.matches('M').count() > 10,
                "{case}: interfaces drawn"
            );
        }
    }
}

#[test]
fn quality_colouring_puts_every_triangle_in_one_class() {
    let mesh = mesh(CASES[1]);
    let mut bytes = Vec::new();
    write_svg(mesh, &mut bytes, SvgColoring::Quality).unwrap();
    let text = String::from_utf8(bytes).unwrap();
    let document = roxmltree::Document::parse(&text).expect("well-formed XML");
    let group = document
        .descendants()
        .find(|n| n.attribute("id") == Some("triangles"))
        .unwrap();
    let mut total = 0;
    for path in group.children().filter(|n| n.has_tag_name("path")) {
        let title = path
            .children()
            .find(|n| n.has_tag_name("title"))
            .and_then(|t| t.text())
            .unwrap();
        assert!(title.starts_with("radius ratio "), "{title}");
        total += path.attribute("d").unwrap().matches('M').count();
    }
    assert_eq!(total, mesh.triangles.len());
}
