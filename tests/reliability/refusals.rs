//! Reliability cases: refusals (filled in by the work on issue 17).

use super::support;

#[test]
fn support_scratch_folders_start_empty() {
    let d = support::scratch("refusals-empty");
    assert!(support::listing(&d).is_empty());
}
