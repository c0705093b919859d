//! The campaign report with replicates (issue 15 item 2, model.md §5.6): a tiny campaign with a seed axis
//! (100 grains, two cells, three seeds) renders the replicate means with 95 % error bars, the mean ± band
//! curves and the tables of campaign-stats.csv and of the envelopes over the seeds; the figure files are
//! valid PNG and SVG, the page's images are those files, and the table's numbers are those computed here by
//! hand from campaign.csv. A campaign without seeds has no replicate section.

mod campaign_support;

use base64::Engine;
use campaign_support::*;
use serde_json::Value;
use std::path::Path;

const REPLICATED: &str = r#"
name = "replicated-report"
[base.sample]
n = 100
initial_porosity = 0.8
[base.output]
series_every = 250
checkpoint_every = 2000
vtk = false
[prepare]
pressure = "10 kPa"
ufr_tolerance = 1e-2
stress_tolerance = 0.02
[consolidate]
ufr_tolerance = 1e-2
stress_tolerance = 0.02
[triaxial]
suction_path = "jump"
strain_per_step = 5e-6
target_axial_strain = 0.02
snapshots = []
ufr_tolerance = 1e-2
stress_tolerance = 0.02
[matrix]
density = ["dense"]
sigma3 = ["20 kPa", "40 kPa"]
suction = ["0 kPa"]
"sample.seed" = [1, 2, 3]
"#;

const FIGURES: [&str; 4] = [
    "replicates-peak-q",
    "replicates-final-ev",
    "replicates-q-0",
    "replicates-ev-0",
];

fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("`{s}` is not a number"))
}

/// The cells of the HTML table row whose first cells are `lead`.
fn table_row(html: &str, lead: &[&str]) -> Vec<String> {
    let start: String = lead.iter().map(|c| format!("<td>{c}</td>")).collect();
    let at = html
        .find(&format!("<tr>{start}"))
        .unwrap_or_else(|| panic!("no table row starting {start}"));
    let row = &html[at..at + html[at..].find("</tr>").unwrap()];
    row.split("<td>")
        .skip(1)
        .map(|c| c.trim_end_matches("</td>").to_string())
        .collect()
}

/// "mean ± half-width" of a cell.
fn plus_minus(cell: &str) -> (f64, f64) {
    let (m, h) = cell
        .split_once(" ± ")
        .unwrap_or_else(|| panic!("`{cell}` is not mean ± half-width"));
    (num(m), num(h))
}

/// Equal to the report's 5 significant digits.
fn close(got: f64, want: f64, what: &str) {
    assert!(
        (got - want).abs() <= 6e-5 * want.abs().max(1e-12),
        "{what}: {got} shown, {want} expected"
    );
}

fn assert_figure_files(out: &Path, id: &str) {
    let png = std::fs::read(out.join("plots").join(format!("{id}.png")))
        .unwrap_or_else(|e| panic!("{id}.png: {e}"));
    assert!(png.starts_with(b"\x89PNG\r\n\x1a\n"), "{id}.png is no PNG");
    let svg = std::fs::read_to_string(out.join("plots").join(format!("{id}.svg"))).unwrap();
    assert!(
        svg.contains("<svg") && svg.trim_end().ends_with("</svg>"),
        "{id}.svg is no SVG document"
    );
}

/// Every figure's embedded image is its PNG file, and every file a caption names exists.
fn assert_images_are_the_files(out: &Path, html: &str) {
    let mut figures = 0;
    for part in html.split("<figure id=\"fig-").skip(1) {
        let id = &part[..part.find('"').unwrap()];
        let src = part.split("src=\"").nth(1).unwrap();
        let src = &src[..src.find('"').unwrap()];
        let data = src
            .strip_prefix("data:image/png;base64,")
            .unwrap_or_else(|| panic!("{id}: image {src:.40} is not an embedded PNG"));
        let bytes = base64::engine::general_purpose::STANDARD
            .decode(data)
            .unwrap();
        let file = std::fs::read(out.join("plots").join(format!("{id}.png"))).unwrap();
        assert!(
            bytes == file,
            "{id}: the page's image is not plots/{id}.png"
        );
        let files = part.split("<span class=\"files\">(").nth(1).unwrap();
        for f in files[..files.find(")</span>").unwrap()].split(", ") {
            assert!(out.join(f).is_file(), "{id}: {f} is missing");
        }
        figures += 1;
    }
    assert!(figures > 0);
}

#[test]
fn replicate_section_with_error_bars_bands_and_the_tables() {
    let root = tmp("report-replicates");
    let file = root.join("replicated.toml");
    std::fs::write(&file, REPLICATED).unwrap();
    let out = root.join("out");
    ok(campaign(file.to_str().unwrap(), &out, &[]));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("<h3>Replicates (model.md §5.6)</h3>"));
    for id in FIGURES {
        assert!(html.contains(&format!("<figure id=\"fig-{id}\">")), "{id}");
        assert_figure_files(&out, id);
    }
    assert_images_are_the_files(&out, &html);

    // The cells' table against campaign.csv, by hand: mean and t(2)·s/√3 of the three seeds.
    let (header, rows) = read_csv(&out.join("campaign.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (s3, kpa) in [(20e3, "20"), (40e3, "40")] {
        let cell: Vec<&Vec<String>> = rows
            .iter()
            .filter(|r| num(&r[col("sigma3")]) == s3)
            .collect();
        assert_eq!(cell.len(), 3);
        let shown = table_row(&html, &["dense", kpa, "0", "3", "1 2 3"]);
        for (k, (q, scale)) in [("peak_q", 1e-3), ("peak_axial_strain", 100.0), ("e0", 1.0)]
            .into_iter()
            .enumerate()
        {
            let v: Vec<f64> = cell.iter().map(|r| num(&r[col(q)]) * scale).collect();
            let mean = v.iter().sum::<f64>() / 3.0;
            let std = (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / 2.0).sqrt();
            let half = 4.3027 * std / 3f64.sqrt();
            let index = [0, 1, 4][k];
            let (m, h) = plus_minus(&shown[5 + index]);
            close(m, mean, &format!("σ3 = {kpa} kPa, {q} mean"));
            close(h, half, &format!("σ3 = {kpa} kPa, {q} half-width"));
        }
    }

    // The envelopes over the seeds: M through the origin as campaign.json gives it.
    let doc: Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("campaign.json")).unwrap()).unwrap();
    let peak = doc["envelope_replicates"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["state"] == "peak")
        .unwrap()
        .clone();
    assert!(html.contains("<h4>Strength envelopes over the seeds</h4>"));
    let shown = table_row(&html, &["dense", "peak", "3"]);
    let (m, h) = plus_minus(&shown[3]);
    let mean = peak["m_origin"]["mean"].as_f64().unwrap();
    close(m, mean, "M through the origin");
    close(
        h,
        peak["m_origin"]["ci95"][1].as_f64().unwrap() - mean,
        "its half-width",
    );
}

#[test]
fn no_replicate_section_without_a_seed_axis() {
    let out = tmp("report-no-seeds").join("out");
    ok(campaign(TINY, &out, &[]));
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(
        !html.contains("Replicates"),
        "a replicate section without seeds"
    );
    assert!(!out.join("campaign-stats.csv").exists());
    let plots: Vec<String> = std::fs::read_dir(out.join("plots"))
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        plots.iter().all(|p| !p.starts_with("replicates-")),
        "{plots:?}"
    );
}
