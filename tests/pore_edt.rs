//! The separable transforms against brute force on random grids, and their independence of the thread
//! count (model.md §4: exact Euclidean distance to the nearest solid voxel centre).

use glam::DVec3;
use proptest::prelude::*;
use unsatdem::pore::Grid;
use unsatdem::pore::raw::{
    BallRows, BitGrid, INF, LIQUID, SOLID, dilate_bits, dilate_sq, edt_sq, power_cover,
};

fn grid(dims: [usize; 3]) -> Grid {
    Grid {
        dims,
        origin: DVec3::ZERO,
        h: 1.0,
    }
}

fn coords(g: &Grid) -> Vec<[i64; 3]> {
    (0..g.len())
        .map(|l| g.coords(l).map(|c| c as i64))
        .collect()
}

fn d2(a: [i64; 3], b: [i64; 3]) -> i64 {
    (0..3).map(|k| (a[k] - b[k]).pow(2)).sum()
}

/// Brute-force squared distance to the nearest solid voxel centre, walls being solid layers at −1, n.
fn brute_edt(g: &Grid, map: &[u8], walls: [bool; 6]) -> Vec<i32> {
    let cs = coords(g);
    let solid: Vec<[i64; 3]> = cs
        .iter()
        .zip(map)
        .filter(|(_, m)| **m == SOLID)
        .map(|(c, _)| *c)
        .collect();
    cs.iter()
        .map(|&u| {
            let mut best = solid.iter().map(|&v| d2(u, v)).min().unwrap_or(i64::MAX);
            for a in 0..3 {
                let n = g.dims[a] as i64;
                if walls[2 * a] {
                    best = best.min((u[a] + 1).pow(2));
                }
                if walls[2 * a + 1] {
                    best = best.min((n - u[a]).pow(2));
                }
            }
            if best == i64::MAX { INF } else { best as i32 }
        })
        .collect()
}

fn arb_case() -> impl Strategy<Value = ([usize; 3], Vec<bool>, [bool; 6])> {
    (1usize..10, 1usize..10, 1usize..40).prop_flat_map(|(a, b, c)| {
        (
            Just([a, b, c]),
            proptest::collection::vec(proptest::bool::weighted(0.15), a * b * c),
            proptest::array::uniform6(any::<bool>()),
        )
    })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn edt_matches_brute_force((dims, solid, walls) in arb_case()) {
        let g = grid(dims);
        let map: Vec<u8> = solid.iter().map(|&s| if s { SOLID } else { LIQUID }).collect();
        prop_assert_eq!(edt_sq(&map, &g, walls), brute_edt(&g, &map, walls));
    }

    #[test]
    fn dilation_matches_brute_force((dims, seed, _w) in arb_case(), cap in 1i32..40) {
        let g = grid(dims);
        let mut work: Vec<i32> = seed.iter().map(|&s| if s { 0 } else { 7 }).collect();
        let cs = coords(&g);
        let want: Vec<i32> = cs.iter().map(|&u| {
            let m = cs.iter().zip(&seed).filter(|(_, s)| **s).map(|(&v, _)| d2(u, v)).min();
            match m { Some(m) if m < cap as i64 => m as i32, _ => INF }
        }).collect();
        dilate_sq(&mut work, &g, cap);
        prop_assert_eq!(work, want);
    }

    #[test]
    fn bit_dilation_matches_brute_force(
        (dims, seed) in (1usize..8, 1usize..8, 1usize..150).prop_flat_map(|(a, b, c)| {
            (Just([a, b, c]), proptest::collection::vec(proptest::bool::weighted(0.03), a * b * c))
        }),
        max_d2 in 0i64..60,
    ) {
        // z-lines up to 150 voxels: several 64-bit words, carries across word boundaries.
        let g = grid(dims);
        let seeds = BitGrid::from_fn(&g, &seed, |&s| s);
        let gas = dilate_bits(&seeds, &g, &BallRows::new(max_d2));
        let cs = coords(&g);
        let want: Vec<bool> = cs
            .iter()
            .map(|&u| cs.iter().zip(&seed).any(|(&v, &s)| s && d2(u, v) <= max_d2))
            .collect();
        prop_assert_eq!(gas, BitGrid::from_fn(&g, &want, |&b| b));
    }

    #[test]
    fn power_cover_matches_brute_force(
        (dims, centre, _w) in arb_case(),
        weights in proptest::collection::vec(1i32..30, 9 * 9 * 39),
    ) {
        let g = grid(dims);
        let w: Vec<i32> = (0..g.len()).map(|l| if centre[l] { weights[l] } else { 0 }).collect();
        let mut work: Vec<i32> = w.iter().map(|&x| if x > 0 { -x } else { INF }).collect();
        let cs = coords(&g);
        let want: Vec<bool> = cs.iter().map(|&u| {
            cs.iter().zip(&w).any(|(&v, &wv)| wv > 0 && d2(u, v) < wv as i64)
        }).collect();
        power_cover(&mut work, &g);
        let got: Vec<bool> = work.iter().map(|&x| x < 0).collect();
        prop_assert_eq!(got, want);
    }
}

#[test]
fn edt_is_independent_of_thread_count() {
    // A larger grid so that the passes split into many tasks.
    let g = grid([37, 53, 70]);
    let mut state = 0x9e3779b97f4a7c15u64;
    let map: Vec<u8> = (0..g.len())
        .map(|_| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            if state.is_multiple_of(97) {
                SOLID
            } else {
                LIQUID
            }
        })
        .collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| edt_sq(&map, &g, [true, false, true, false, false, true]))
    };
    let one = run(1);
    assert_eq!(one, run(3));
    assert_eq!(one, run(8));
}
