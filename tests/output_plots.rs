//! Every figure kind renders as a valid PNG (decoded, expected size, something drawn) and a
//! well-formed SVG of the expected size carrying its axis labels.

use glam::DVec3;
use unsatdem::analysis::{AngularDistribution, Histogram, SwccSummary, fit_envelope};
use unsatdem::output::plots::figures::{self, ChiPoint, Curve, EnvelopeGroup};
use unsatdem::output::plots::{
    Chart, Series, Style, XyChart, log_ticks, range_with_min_span, render_png, render_svg,
};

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
        figures::sr_suction(&sr, &beyond),
        figures::swcc(&sr, &beyond, Some((&fit, 5))),
        figures::swcc(&sr[..2], &[], None),
        figures::chi_chi_cap_sr(&[
            ChiPoint {
                sr: 0.9,
                chi: Some(0.8),
                chi_cap: Some(0.8),
                extrapolated: false,
            },
            ChiPoint {
                sr: 0.1,
                chi: Some(0.2),
                chi_cap: Some(0.2),
                extrapolated: true,
            },
        ]),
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

#[test]
fn log_axis_ticks_fall_at_1_2_5_per_decade() {
    assert_eq!(log_ticks(10.0, 100.0), vec![10.0, 20.0, 50.0, 100.0]);
    assert_eq!(
        log_ticks(3.0, 700.0),
        vec![5.0, 10.0, 20.0, 50.0, 100.0, 200.0, 500.0]
    );
    assert_eq!(log_ticks(1e-3, 2e-3), vec![1e-3, 2e-3]);
    assert!(
        log_ticks(0.0, 10.0).is_empty(),
        "no ticks without a positive range"
    );
    // The SWCC figure's SVG carries the 1-2-5 labels of its decade, not only 10 and 100.
    let sr: Vec<(f64, f64)> = [12e3, 20e3, 30e3, 45e3, 60e3, 80e3]
        .iter()
        .map(|&s: &f64| (s, 1.0 / (1.0 + (s / 4e4).powi(3))))
        .collect();
    let svg = render_svg(&figures::swcc(&sr, &[], None), 900, 600).unwrap();
    // plotters writes each text on its own line.
    let texts: Vec<&str> = svg.lines().map(str::trim).collect();
    for label in ["10", "20", "50", "100"] {
        assert!(
            texts.contains(&label),
            "tick label {label} in the SWCC figure"
        );
    }
}

fn xy_of(c: &Chart) -> &XyChart {
    match c {
        Chart::Xy(x) => x,
        _ => panic!("an x–y chart"),
    }
}

#[test]
fn swcc_figure_refuses_a_fit_below_five_points_and_draws_the_one_given() {
    let fit = SwccSummary {
        alpha: 1.0 / 25e3,
        n: 2.5,
        m: 0.6,
        r2: 0.995,
        air_entry: 12e3,
        residual_suction: 120e3,
    };
    let on_curve = |s: &[f64]| -> Vec<(f64, f64)> { s.iter().map(|&s| (s, fit.sr(s))).collect() };
    let few = on_curve(&[10e3, 20e3, 40e3]);
    // No fit with 3 resolved points: the figure says why, draws no curve.
    let c = figures::swcc(&few, &[], None);
    let x = xy_of(&c);
    assert!(
        x.series.iter().all(|s| s.style != Style::Line),
        "no curve drawn"
    );
    assert!(
        x.notes
            .iter()
            .any(|n| n.contains("3 resolved points") && n.contains("at least 5")),
        "{:?}",
        x.notes
    );
    // A fit through 3 points (an old folder) is drawn with a warning.
    let c = figures::swcc(&few, &[], Some((&fit, 3)));
    assert!(xy_of(&c).notes.iter().any(|n| n.contains("only 3 points")));
    // Through 6 points: the curve, its point count in the legend, extrapolated points hollow, no note.
    let six = on_curve(&[5e3, 10e3, 15e3, 20e3, 30e3, 40e3]);
    let beyond = on_curve(&[100e3]);
    let c = figures::swcc(&six, &beyond, Some((&fit, 6)));
    let x = xy_of(&c);
    assert!(x.notes.is_empty(), "{:?}", x.notes);
    let curve = x.series.iter().find(|s| s.style == Style::Line).unwrap();
    assert!(curve.label.contains("fit of 6 points"), "{}", curve.label);
    let last = curve.points.last().unwrap();
    assert!((last.0 - 100.0).abs() < 1e-9 && (last.1 - fit.sr(100e3)).abs() < 1e-12);
    let hollow = x.series.iter().find(|s| s.style == Style::Hollow).unwrap();
    assert_eq!(hollow.points, vec![(100.0, fit.sr(100e3))]);
    assert!(hollow.label.contains("extrapolated"));
    // An extrapolated point that is not on the curve drawn is called out.
    let c = figures::swcc(&six, &[(100e3, 0.5)], Some((&fit, 6)));
    assert!(
        xy_of(&c)
            .notes
            .iter()
            .any(|n| n.contains("not on the curve"))
    );
}

#[test]
fn chi_and_chi_cap_have_distinct_markers_and_a_note_when_they_coincide() {
    let p = |sr: f64, chi: f64, cap: f64, extrapolated: bool| ChiPoint {
        sr,
        chi: Some(chi),
        chi_cap: Some(cap),
        extrapolated,
    };
    let same = [
        p(1.0, 0.52, 0.5201, false),
        p(0.3, 0.51, 0.51, false),
        p(0.07, 0.18, 0.18, true),
    ];
    let c = figures::chi_chi_cap_sr(&same);
    let x = xy_of(&c);
    let style = |label: &str| {
        x.series
            .iter()
            .find(|s| s.label.starts_with(label))
            .map(|s| s.style)
    };
    assert_eq!(style("χ = ("), Some(Style::Points));
    assert_eq!(style("χᶜᵃᵖ = "), Some(Style::Hollow));
    assert_eq!(style("χ at extrapolated"), Some(Style::Points));
    assert_eq!(style("χᶜᵃᵖ at extrapolated"), Some(Style::Hollow));
    let at_extrapolated = x
        .series
        .iter()
        .find(|s| s.label == "χ at extrapolated Sr")
        .unwrap();
    assert_eq!(at_extrapolated.points, vec![(0.07, 0.18)]);
    assert!(
        x.notes.iter().any(|n| n.contains("coincide")),
        "{:?}",
        x.notes
    );
    let apart = [p(1.0, 0.9, 0.5, false), p(0.5, 0.6, 0.3, false)];
    assert!(xy_of(&figures::chi_chi_cap_sr(&apart)).notes.is_empty());
}

#[test]
fn a_minimum_span_keeps_noise_on_a_constant_from_filling_the_axis() {
    let noisy = [10.0, 10.003, 9.997, 10.001];
    let (lo, hi) = range_with_min_span(noisy.iter().copied(), 0.05, 2.0);
    assert!((hi - lo - 2.0).abs() < 1e-12 && (0.5 * (lo + hi) - 10.0).abs() < 1e-3);
    // A range wider than the minimum is left as the data give it.
    let (lo, hi) = range_with_min_span([0.0, 10.0].into_iter(), 0.0, 2.0);
    assert_eq!((lo, hi), (0.0, 10.0));
    // Notes render under the plot (in the SVG).
    let mut c = XyChart {
        title: "t".into(),
        x_label: "x".into(),
        y_label: "y".into(),
        series: vec![Series::new("a", vec![(0.0, 1.0), (1.0, 2.0)], Style::Line)],
        log_x: false,
        x_range: None,
        y_range: None,
        notes: vec![],
    };
    c.notes.push("a note under the plot".into());
    assert!(
        render_svg(&Chart::Xy(c), 600, 400)
            .unwrap()
            .contains("a note under the plot")
    );
}
