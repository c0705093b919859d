//! The fuzz targets of `fuzz/` on stable Rust: inputs drawn by proptest from the repository's own scenarios,
//! campaigns, packings and a checkpoint, mutated (bytes flipped, cut, duplicated, hostile tokens inserted),
//! plus plain random bytes. The property (model.md §7): a reader returns an error or a value, never
//! panics, and never allocates more than `ALLOCATION_BOUND` for one input. The run is bounded in time
//! (`UNSATDEM_FUZZ_SECONDS`, default 10 s per target); the draws come from a fixed seed, so a longer run
//! replays a shorter one and goes on.

#[path = "../fuzz/src/lib.rs"]
mod targets;

use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{Config, RngSeed, TestRunner};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Bytes allocated now and the most since the last reset, over the whole process.
static CURRENT: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

struct Counting;

// SAFETY: every call is forwarded unchanged to the system allocator; only counters are updated beside it.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the caller's contract for `alloc` is passed on to `System`.
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let now = CURRENT.fetch_add(layout.size(), Ordering::Relaxed) + layout.size();
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` was allocated by `alloc` above with this layout, as the caller guarantees.
        unsafe { System.dealloc(ptr, layout) };
        CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller's contract for `realloc` is passed on to `System`.
        let p = unsafe { System.realloc(ptr, layout, new_size) };
        if !p.is_null() {
            CURRENT.fetch_sub(layout.size(), Ordering::Relaxed);
            let now = CURRENT.fetch_add(new_size, Ordering::Relaxed) + new_size;
            PEAK.fetch_max(now, Ordering::Relaxed);
        }
        p
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The most one input may allocate beyond what was allocated before it: a fixed 64 MiB (a whole parsed
/// scenario or a checkpoint of a small run needs well under 1 MiB) plus 512 bytes per input byte (a parsed
/// TOML table or a packing row is a few tens of bytes per input byte). An input that passes it describes
/// work (a billion grains, a lattice of 10⁹ points) and must be refused by the memory estimate, not built.
fn allocation_bound(input_len: usize) -> usize {
    (64 << 20) + 512 * input_len
}

/// Fragments that readers must survive: syntax, non-finite and huge numbers, bad units, huge counts.
const TOKENS: &[&str] = &[
    "=",
    "\"",
    "[",
    "]",
    "{",
    "}",
    ",",
    "\n",
    "#",
    "-",
    ".",
    "0",
    "-0",
    "1e309",
    "-1e309",
    "nan",
    "inf",
    "1e-320",
    "18446744073709551616",
    "9223372036854775807",
    "\u{0}",
    "é",
    "true",
    "\"1e9 kPa\"",
    "\"-5 kPa\"",
    "\"10 furlongs\"",
    "\"nan Pa\"",
    "[[stages]]\n",
    "type = \"triaxial\"\n",
    "type = \"desaturation\"\n",
    "n = 1000000000\n",
    "lattice = 1000000001\n",
    "[matrix]\n",
    "suction = [\"0 kPa\", \"40 kPa\"]\n",
    "\"sample.seed\" = [1, 2, 3]\n",
    "x,y,z,radius\n",
    "# box 0,0,0,1,1,1\n",
    "1,2,3,4\n",
    "nan,nan,nan,nan\n",
    "[base.sample]\n",
    "from = \"..\"\n",
];

/// One edit of a seed; positions are taken modulo the current length.
#[derive(Debug, Clone)]
enum Edit {
    Flip(usize, u8),
    Delete(usize, usize),
    Insert(usize, usize),
    Duplicate(usize, usize),
    Truncate(usize),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(at, b)| Edit::Flip(at, b)),
        (any::<usize>(), 1usize..64).prop_map(|(at, n)| Edit::Delete(at, n)),
        (any::<usize>(), 0..TOKENS.len()).prop_map(|(at, t)| Edit::Insert(at, t)),
        (any::<usize>(), 1usize..256).prop_map(|(at, n)| Edit::Duplicate(at, n)),
        any::<usize>().prop_map(Edit::Truncate),
    ]
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit]) -> Vec<u8> {
    for e in edits {
        let len = bytes.len().max(1);
        match *e {
            Edit::Flip(at, b) if !bytes.is_empty() => bytes[at % len] = b,
            Edit::Delete(at, n) if !bytes.is_empty() => {
                let a = at % len;
                bytes.drain(a..(a + n).min(bytes.len()));
            }
            Edit::Insert(at, t) => {
                let a = at % (bytes.len() + 1);
                bytes.splice(a..a, TOKENS[t].bytes());
            }
            Edit::Duplicate(at, n) if !bytes.is_empty() => {
                let a = at % len;
                let piece = bytes[a..(a + n).min(bytes.len())].to_vec();
                bytes.splice(a..a, piece);
            }
            Edit::Truncate(at) => bytes.truncate(at % (bytes.len() + 1)),
            _ => {}
        }
    }
    bytes
}

/// Inputs of one target: a mutated seed (nine times in ten) or random bytes.
fn inputs(seeds: Vec<Vec<u8>>) -> impl Strategy<Value = Vec<u8>> {
    let n = seeds.len();
    prop_oneof![
        9 => (0..n, prop::collection::vec(edit(), 1..8))
            .prop_map(move |(k, edits)| apply(seeds[k].clone(), &edits)),
        1 => prop::collection::vec(any::<u8>(), 0..512),
    ]
}

fn budget() -> Duration {
    let secs = std::env::var("UNSATDEM_FUZZ_SECONDS")
        .ok()
        .and_then(|v| v.parse::<f64>().ok())
        .unwrap_or(10.0);
    Duration::from_secs_f64(secs)
}

/// Run `target` on drawn inputs until the time budget is spent; a failing input is saved to a file named
/// in the panic message, to replay with `cargo +nightly fuzz run <target> <file>`.
fn drive(target: &str) {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let seeds = targets::seeds(target, root);
    assert!(!seeds.is_empty(), "{target}: no seeds");
    if let Some(dir) = std::env::var_os("UNSATDEM_FUZZ_CORPUS") {
        write_corpus(&std::path::Path::new(&dir).join(target), &seeds);
    }
    let strategy = inputs(seeds.clone());
    let config = Config {
        rng_seed: RngSeed::Fixed(0x756e_7361_7464_656d),
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner = TestRunner::new(config);
    let started = Instant::now();
    let (mut executions, mut largest) = (0u64, 0usize);
    let inputs = seeds.into_iter().map(Ok).chain(std::iter::repeat_with(|| {
        strategy.new_tree(&mut runner).map(|t| t.current())
    }));
    for input in inputs {
        if started.elapsed() > budget() && executions > 0 {
            break;
        }
        let input = input.expect("strategy draws");
        let save = || {
            let p = std::path::Path::new(env!("CARGO_TARGET_TMPDIR"))
                .join(format!("fuzz-{target}-failure-{executions}"));
            std::fs::write(&p, &input).expect("failing input saved");
            p
        };
        let before = CURRENT.load(Ordering::Relaxed);
        PEAK.store(before, Ordering::Relaxed);
        let outcome = std::panic::catch_unwind(|| targets::run(target, &input));
        let extra = PEAK.load(Ordering::Relaxed).saturating_sub(before);
        if outcome.is_err() {
            panic!("{target}: panicked on input saved as {}", save().display());
        }
        assert!(
            extra <= allocation_bound(input.len()),
            "{target}: allocated {extra} bytes for an input of {} bytes, saved as {}",
            input.len(),
            save().display()
        );
        largest = largest.max(extra);
        executions += 1;
    }
    eprintln!(
        "{target}: {executions} executions in {:.1} s, largest allocation {:.1} KiB",
        started.elapsed().as_secs_f64(),
        largest as f64 / 1024.0
    );
}

/// The seeds as libFuzzer's starting corpus (`UNSATDEM_FUZZ_CORPUS=fuzz/corpus`, see fuzz/README.md).
fn write_corpus(dir: &std::path::Path, seeds: &[Vec<u8>]) {
    std::fs::create_dir_all(dir).expect("corpus folder");
    for (k, bytes) in seeds.iter().enumerate() {
        std::fs::write(dir.join(format!("seed-{k:03}")), bytes).expect("seed written");
    }
}

#[test]
fn readers_return_an_error_or_a_value_and_stay_within_the_allocation_bound() {
    // One test for all targets: the allocation counters are process-wide.
    for target in targets::TARGETS {
        drive(target);
    }
}
