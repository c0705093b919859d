//! Every figure kind renders as a valid PNG (decoded, expected size, something drawn) and a
//! well-formed SVG of the expected size carrying its axis labels.

use glam::DVec3;
use unsatdem::analysis::{AngularDistribution, Histogram, SwccSummary, fit_envelope};
use unsatdem::output::plots::figures::{self, Curve, EnvelopeGroup};
use unsatdem::output::plots::{Chart, render_png, render_svg};

fn charts() -> Vec<Chart> {
    let tests: Vec<Curve> = (1..=3)
        .map(|k| {
            let pts = (0..=50)
                .map(|i| {
                    let e = i as f64 * 0.004;
                    (e, 1e4 * k as f64 * (1.0 - (-30.0 * e).exp()))
                })
                .collect();
            Curve::new(format!("σ3 = {} kPa", 10 * k), pts)
        })
        .collect();
    let suction: Vec<(f64, f64)> = [0.0, 10e3, 20e3, 50e3, 100e3, 200e3]
        .iter()
        .map(|&s: &f64| (s, 1e-3 * (s / 1e5).sqrt()))
        .collect();
    let fit = SwccSummary {
        alpha: 1.0 / 25e3,
        n: 2.5,
        m: 0.6,
        r2: 0.995,
        air_entry: 12e3,
        residual_suction: 120e3,
    };
    let sr: Vec<(f64, f64)> = [5e3, 10e3, 20e3, 40e3]
        .iter()
        .map(|&s| (s, fit.sr(s)))
        .collect();
    let beyond: Vec<(f64, f64)> = [100e3, 300e3].iter().map(|&s| (s, fit.sr(s))).collect();
    let h = Histogram::of(
        &(0..500)
            .map(|k| (k % 37) as f64 * 0.3e-6)
            .collect::<Vec<_>>(),
        1e-6,
    );
    let dirs: Vec<DVec3> = (0..2000)
        .map(|k| {
            let z = (k as f64 + 0.5) / 1000.0 - 1.0;
            let p = k as f64 * 2.399963;
            let s = (1.0 - z * z).sqrt();
            DVec3::new(s * p.cos(), 1.4 * z, s * p.sin())
        })
        .collect();
    let ad = AngularDistribution::estimate(&dirs, None, 1, 18);
    let env_pts = vec![(15e3, 20e3), (60e3, 75e3), (130e3, 160e3)];
    vec![
        figures::deviator_stress(&tests),
        figures::volumetric_strain_axial(&tests),
        figures::void_ratio_axial(&tests),
        figures::volumetric_strain_suction(&[Curve::new("drying", suction.clone())]),
        figures::void_ratio_suction(&[Curve::new("drying", suction.clone())]),
        figures::sr_suction(&[Curve::new("Sr", sr.clone())]),
        figures::swcc(&sr, &beyond, Some(&fit)),
        figures::chi_sr(&[Curve::new("χ", vec![(1.0, 0.95), (0.6, 0.5), (0.2, 0.15)])]),
        figures::coordination_suction(&[Curve::new("Z", suction.clone())]),
        figures::force_histogram(&h, "contact"),
        figures::rose(&ad, "contact normals"),
        figures::strength_envelope(
            "Peak strength",
            &[EnvelopeGroup {
                label: "dense".into(),
                fit: fit_envelope(&env_pts),
                points: env_pts,
            }],
        ),
    ]
}

/// Start tags balance end tags (comments, declarations and self-closing tags allowed).
fn well_formed(xml: &str) -> bool {
    let mut stack: Vec<String> = Vec::new();
    let mut rest = xml;
    while let Some(start) = rest.find('<') {
        rest = &rest[start..];
        let (end_pat, skip) = if rest.starts_with("<!--") {
            ("-->", 3)
        } else {
            (">", 1)
        };
        let Some(end) = rest.find(end_pat) else {
            return false;
        };
        let tag = &rest[1..end];
        rest = &rest[end + skip..];
        if tag.starts_with('?') || tag.starts_with('!') {
            continue;
        }
        if let Some(name) = tag.strip_prefix('/') {
            if stack.pop().as_deref() != Some(name.trim()) {
                return false;
            }
        } else if !tag.ends_with('/') {
            stack.push(tag.split_whitespace().next().unwrap_or("").to_string());
        }
    }
    stack.is_empty()
}

fn labels(c: &Chart) -> Vec<String> {
    match c {
        Chart::Xy(x) => vec![x.x_label.clone(), x.y_label.clone()],
        Chart::Bars(b) => vec![b.x_label.clone(), b.y_label.clone()],
        Chart::Rose(r) => vec![r.radius_label.clone()],
    }
}

fn svg_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[test]
fn every_figure_renders_png_and_svg_of_the_expected_size() {
    for (w, h) in [(900u32, 600u32), (640, 640)] {
        for chart in charts() {
            let png_bytes = render_png(&chart, w, h).unwrap();
            assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n");
            let dec = png::Decoder::new(std::io::Cursor::new(&png_bytes));
            let mut reader = dec.read_info().unwrap();
            let info = reader.info();
            assert_eq!((info.width, info.height), (w, h), "{}", chart.title());
            let mut buf = vec![0; reader.output_buffer_size()];
            let frame = reader.next_frame(&mut buf).unwrap();
            let px = &buf[..frame.buffer_size()];
            let dark = px.chunks(3).filter(|p| p.iter().all(|&c| c < 100)).count();
            let colour = px
                .chunks(3)
                .filter(|p| p.iter().max().unwrap() - p.iter().min().unwrap() > 60)
                .count();
            assert!(dark > 500, "{}: text and axes drawn", chart.title());
            assert!(colour > 200, "{}: data drawn in colour", chart.title());

            let svg = render_svg(&chart, w, h).unwrap();
            assert!(
                svg.contains(&format!("width=\"{w}\"")) && svg.contains(&format!("height=\"{h}\""))
            );
            assert!(well_formed(&svg), "{}: SVG not well formed", chart.title());
            for l in labels(&chart) {
                assert!(
                    svg.contains(&svg_escape(&l)),
                    "{}: label {l:?} missing",
                    chart.title()
                );
            }
            assert!(svg.contains(&svg_escape(chart.title())), "title in the SVG");
        }
    }
}

#[test]
fn empty_data_still_renders() {
    let c = figures::deviator_stress(&[]);
    let png_bytes = render_png(&c, 300, 200).unwrap();
    assert_eq!(&png_bytes[..8], b"\x89PNG\r\n\x1a\n");
    assert!(well_formed(&render_svg(&c, 300, 200).unwrap()));
    let h = figures::force_histogram(&Histogram::of(&[], 1e-6), "capillary");
    assert!(well_formed(&render_svg(&h, 300, 200).unwrap()));
}
