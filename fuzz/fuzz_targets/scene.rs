//! Fuzz target: arbitrary bytes as a scene file (the shipped subject file beside it), through
//! the parser, the validator and the model builder. Any panic is a bug; a clear error is the
//! expected answer to nearly every input.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    // Relative subject paths resolve next to the shipped scenes.
    let path = Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/../scenes/fuzzed.ron"));
    if let Ok(scene) = squatjump::scene::parse_scene(path, text, &[]) {
        let _ = squatjump::Model::try_build(&scene);
    }
});
