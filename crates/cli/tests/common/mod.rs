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

/// The JSON document at `path`; panics naming the file if it cannot be read.
pub fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    serde_json::from_str(&text).unwrap()
}
