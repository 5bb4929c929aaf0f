//! MCAP demonstrations: `lfo::demo::mcap::read_bytes` on arbitrary bytes (summary/index
//! reading, chunk decompression, schema and message decoding). Any `Err` is accepted.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    let _ = lfo::demo::mcap::read_bytes(std::path::Path::new("fuzz.mcap"), data);
});
