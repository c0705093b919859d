//! libFuzzer entry of the `campaign` target (see src/lib.rs for the property it checks).
#![no_main]

libfuzzer_sys::fuzz_target!(|data: &[u8]| unsatdem_fuzz::campaign(data));
