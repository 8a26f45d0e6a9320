//! libFuzzer target: bytes as a TOML and as a JSON scene, never a panic; what parses is
//! validated, built (up to `granet::fuzz::FUZZ_BUILD_LIMIT` particles) with its invariants
//! checked, and small scenes are checked and solved. See `granet::fuzz::scene_bytes` and
//! docs/FINDINGS.md ("Fuzzing the scene parser").
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    granet::fuzz::scene_bytes(data);
});
