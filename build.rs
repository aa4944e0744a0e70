//! Build script: computes the token hash and the imports of every module of the source tree
//! (see `src/pipeline/codehash.rs`) and the git commit of the checkout, if there is one.

#[path = "src/pipeline/codehash.rs"]
#[allow(dead_code)]
mod codehash;

use std::path::Path;
use std::process::Command;

fn main() {
    println!("cargo:rerun-if-changed=src");
    println!("cargo:rerun-if-changed=build.rs");
    let src = Path::new("src");
    let modules = codehash::scan_tree(src).unwrap_or_else(|e| panic!("build.rs: {e}"));
    let out = std::env::var("OUT_DIR").expect("OUT_DIR");
    std::fs::write(
        Path::new(&out).join("code_fingerprints.rs"),
        codehash::render_table(&modules),
    )
    .expect("build.rs: cannot write the code fingerprint table");

    // The commit the binary was built from, when this is a git checkout with git installed.
    // The run records prefer the commit found at run time; this is the fallback.
    let commit = Command::new("git")
        .args(["rev-parse", "HEAD"])
        .output()
        .ok()
        .filter(|o| o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default();
    println!("cargo:rustc-env=SWIMOPT_BUILD_GIT_COMMIT={commit}");

    // The Cargo.lock the binary is built with (reported by `swimopt provenance`).
    println!("cargo:rerun-if-changed=Cargo.lock");
    let lock = std::fs::read("Cargo.lock")
        .map(|b| {
            use sha2::Digest;
            sha2::Sha256::digest(&b)
                .iter()
                .map(|x| format!("{x:02x}"))
                .collect::<String>()
        })
        .unwrap_or_default();
    println!("cargo:rustc-env=SWIMOPT_CARGO_LOCK_SHA256={lock}");
}
