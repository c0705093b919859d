//! The fuzz targets of unsatdem's input readers: the scenario parser, the packing CSV reader, the checkpoint
//! reader and the campaign parser. Each takes arbitrary bytes and must return an error or a value, never
//! panic; a value must also survive its own round trip (written back and read again, it is the same). The
//! allocation bound is checked by the callers: libFuzzer's `-malloc_limit_mb` (see README.md) and the
//! counting allocator of the stable-Rust driver in tests/fuzz_inputs.rs, which includes this file.

use std::path::Path;
use unsatdem::campaign::{CampaignSpec, Plan};
use unsatdem::geometry::{Packing, packing_csv_string, read_packing_str};
use unsatdem::lab::Run;
use unsatdem::output::checkpoint::{build_id, decode_checkpoint, encode, frame};
use unsatdem::scenario::Scenario;

/// The targets, by name (the libFuzzer binaries and the corpus folders carry these names).
pub const TARGETS: [&str; 4] = ["scenario", "packing", "checkpoint", "campaign"];

/// Run target `name` on `data`.
pub fn run(name: &str, data: &[u8]) {
    match name {
        "scenario" => scenario(data),
        "packing" => packing(data),
        "checkpoint" => checkpoint(data),
        "campaign" => campaign(data),
        _ => panic!("no fuzz target {name}"),
    }
}

/// A scenario file: parsed and validated; a scenario that parses resolves to TOML that parses back to it.
pub fn scenario(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(s) = Scenario::from_toml(text, "fuzz.toml") {
        let again = Scenario::from_toml(&s.to_toml(), "resolved")
            .unwrap_or_else(|e| panic!("the resolved scenario does not parse back: {e}"));
        assert_eq!(
            again, s,
            "the resolved scenario parses back to another scenario"
        );
    }
}

/// A packing CSV: read; a packing that reads is written and read back to the same spheres and box.
pub fn packing(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(p) = read_packing_str(text) {
        let text = packing_csv_string(&p, "round trip")
            .unwrap_or_else(|e| panic!("a packing that reads does not write: {e}"));
        let again: Packing = read_packing_str(&text)
            .unwrap_or_else(|e| panic!("a written packing does not read back: {e}"));
        assert_eq!(again, p, "a packing reads back as another packing");
    }
}

/// A checkpoint: the first byte chooses whether the rest is the whole file (header included: the header
/// checks) or a payload framed with a valid header and checksum (the decoder of the run's state itself).
/// A state that decodes encodes again without a panic.
pub fn checkpoint(data: &[u8]) {
    let Some((&mode, rest)) = data.split_first() else {
        return;
    };
    let file = if mode % 2 == 0 {
        rest.to_vec()
    } else {
        frame(rest)
    };
    if let Ok((run, _covered)) = decode_checkpoint::<Run>(&file, "fuzz checkpoint") {
        let _ = encode(&run);
    }
}

/// A campaign file: parsed, its relative paths resolved against a folder that does not exist; a campaign
/// that parses is planned (its matrix expanded into jobs).
pub fn campaign(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let dir = Path::new("/nonexistent-unsatdem-fuzz");
    if let Ok(spec) = CampaignSpec::parse(text, "fuzz.toml", dir) {
        let _ = Plan::new(&spec);
    }
}

/// The seed inputs of target `name`: the repository's own files (`root` is the repository) and, for the
/// checkpoint, the checkpoint of a small generated run in both modes.
pub fn seeds(name: &str, root: &Path) -> Vec<Vec<u8>> {
    let files = |dirs: &[&str], ext: &str| -> Vec<Vec<u8>> {
        let mut out = Vec::new();
        for d in dirs {
            let Ok(entries) = std::fs::read_dir(root.join(d)) else {
                continue;
            };
            let mut paths: Vec<_> = entries.flatten().map(|e| e.path()).collect();
            paths.sort();
            for p in paths {
                if p.extension().is_some_and(|x| x == ext) {
                    out.push(std::fs::read(&p).expect("seed file reads"));
                }
            }
        }
        out
    };
    match name {
        "scenario" => files(&["scenarios", "scenarios/demo"], "toml"),
        "campaign" => files(&["campaigns", "tests/data/campaign"], "toml"),
        "packing" => small_packings(root),
        "checkpoint" => checkpoint_seeds(),
        _ => panic!("no fuzz target {name}"),
    }
}

/// The packing seeds: the small test packings (the large ones make every execution slow).
fn small_packings(root: &Path) -> Vec<Vec<u8>> {
    [
        "tests/data/capillary/packing400.csv",
        "tests/data/pore/cluster22.csv",
    ]
    .iter()
    .map(|f| std::fs::read(root.join(f)).expect("seed packing reads"))
    .collect()
}

/// A generated 30-grain run before its first step, as a whole file (mode 0) and as a payload (mode 1).
fn checkpoint_seeds() -> Vec<Vec<u8>> {
    let s = Scenario::from_toml(
        "[sample]\nn = 30\nseed = 1\n[[stages]]\ntype = \"prepare\"\npressure = \"10 kPa\"\n",
        "seed scenario",
    )
    .expect("seed scenario parses");
    let world = unsatdem::lab::setup::initial_world(&s, Path::new(".")).expect("seed world");
    let file = encode(&Run::new(s, world));
    // magic, version length, version, an empty table of covered files (its count), length, checksum
    let header = 8 + 4 + build_id().len() + 4 + 16;
    let mut whole = vec![0u8];
    whole.extend_from_slice(&file);
    let mut payload = vec![1u8];
    payload.extend_from_slice(&file[header..]);
    vec![whole, payload]
}
