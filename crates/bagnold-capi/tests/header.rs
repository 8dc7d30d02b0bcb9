//! The committed header `include/bagnold.h` is exactly what cbindgen generates from the
//! crate's source with `cbindgen.toml` (byte for byte: a C user compiles against the
//! committed file). `BAGNOLD_BLESS=1` rewrites it instead.

use std::path::Path;

#[test]
fn committed_header_matches_cbindgen() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"));
    let config = cbindgen::Config::from_file(dir.join("cbindgen.toml")).unwrap();
    let mut out = Vec::new();
    cbindgen::Builder::new()
        .with_config(config)
        .with_src(dir.join("src/lib.rs"))
        .generate()
        .expect("cbindgen parses the crate")
        .write(&mut out);
    let generated = String::from_utf8(out).unwrap();
    let path = dir.join("include/bagnold.h");
    if std::env::var_os("BAGNOLD_BLESS").is_some() {
        std::fs::write(&path, &generated).unwrap();
    }
    let committed = std::fs::read_to_string(&path).unwrap_or_default();
    assert!(
        committed == generated,
        "include/bagnold.h is not what cbindgen generates; regenerate it with \
         BAGNOLD_BLESS=1 cargo test -p bagnold-capi --test header"
    );
}
