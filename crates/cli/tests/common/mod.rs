//! Helpers the CLI integration tests share: run the `ffdkit` binary, read what it printed and
//! wrote.
//!
//! Each test binary includes this module with `mod common;` and uses only some of it, hence the
//! `dead_code` allowance.
#![allow(dead_code)]

use std::ffi::OsStr;
use std::path::Path;
use std::process::{Command, Output};

/// Runs the `ffdkit` binary built for these tests with `args`, in the test's working directory.
pub fn ffdkit<S: AsRef<OsStr>>(args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffdkit"))
        .args(args)
        .output()
        .expect("running ffdkit")
}

/// Runs the `ffdkit` binary with `args` in the working directory `dir` (relative paths in
/// `args` are read and written there).
pub fn ffdkit_in<S: AsRef<OsStr>>(dir: &Path, args: &[S]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_ffdkit"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("running ffdkit")
}

/// What a run printed on stderr, as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// A temp path as the `&str` argument the binary gets (temp paths are UTF-8 here).
pub fn s(p: &Path) -> &str {
    p.to_str().expect("utf-8 temp path")
}

/// The names of the entries of `dir`, sorted.
pub fn files_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

/// Every file under `dir` (relative name, bytes), sorted; empty when `dir` does not exist.
pub fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut all = Vec::new();
    if !dir.is_dir() {
        return all;
    }
    for name in files_in(dir) {
        let path = dir.join(&name);
        if path.is_dir() {
            for (sub, bytes) in snapshot(&path) {
                all.push((format!("{name}/{sub}"), bytes));
            }
        } else {
            all.push((name, std::fs::read(&path).unwrap()));
        }
    }
    all
}

/// The JSON document at `path`; panics naming the file if it cannot be read.
pub fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}

/// The JSON chunk of the binary glTF at `path`, after checking its 12-byte header (magic
/// `glTF`, version 2, total length equal to the file's) and that the first chunk is JSON and
/// fits in the file.
pub fn glb_json(path: &Path) -> serde_json::Value {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let u32_at = |i: usize| u32::from_le_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
    assert!(bytes.len() >= 20, "{}: too short", path.display());
    assert_eq!(&bytes[..4], b"glTF", "{}: magic", path.display());
    assert_eq!(u32_at(4), 2, "{}: version", path.display());
    assert_eq!(u32_at(8), bytes.len(), "{}: length header", path.display());
    let json_len = u32_at(12);
    assert_eq!(&bytes[16..20], b"JSON", "{}: first chunk", path.display());
    assert!(
        20 + json_len <= bytes.len(),
        "{}: JSON chunk",
        path.display()
    );
    serde_json::from_slice(&bytes[20..20 + json_len]).unwrap()
}

/// `ffdkit synth boat --out DIR --planks PLANKS --points-per-plank POINTS --seed SEED`, asserted
/// to succeed.
pub fn synth_boat(dir: &Path, planks: usize, points: usize, seed: u64) {
    let (planks, points, seed) = (planks.to_string(), points.to_string(), seed.to_string());
    let out = ffdkit(&[
        "synth",
        "boat",
        "--out",
        s(dir),
        "--planks",
        &planks,
        "--points-per-plank",
        &points,
        "--seed",
        &seed,
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
}
