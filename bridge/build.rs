//! Builds the one C++ translation unit of the CGAL bridge.
//!
//! CGAL 5.5 is header-only (Debian's `libcgal-dev`); it needs C++17, `-frounding-math`
//! (interval arithmetic of the filtered predicates relies on the rounding mode being honoured),
//! and the `gmp` and `mpfr` libraries (the exact number types of the exact-constructions kernel).

fn main() {
    cxx_build::bridge("src/ffi.rs")
        .file("cpp/cgal_bridge.cc")
        .include("include")
        .std("c++17")
        .flag("-frounding-math")
        // No fused multiply-adds: with the workspace's target-cpu=native, cc stops passing
        // -march=x86-64 and GCC compiles for its configured default, which on some
        // distributions has FMA; fused or not, the bridge's arithmetic stays the same bits.
        .flag("-ffp-contract=off")
        .flag("-O2")
        // No debug info for the bridge in any profile (cc's default follows cargo's): with -g,
        // CGAL's template names were 27 MB of debug strings in every binary that links it.
        // Profilers still find its functions in the symbol table.
        .debug(false)
        // CGAL's and boost's own headers are noisy at -Wall; their warnings are not ours.
        .flag_if_supported("-Wno-unused-parameter")
        .flag_if_supported("-Wno-deprecated-declarations")
        .compile("cgal_bridge");

    println!("cargo:rustc-link-lib=mpfr");
    println!("cargo:rustc-link-lib=gmp");
    println!("cargo:rerun-if-changed=src/ffi.rs");
    println!("cargo:rerun-if-changed=cpp/cgal_bridge.cc");
    println!("cargo:rerun-if-changed=include/cgal_bridge.h");
}
