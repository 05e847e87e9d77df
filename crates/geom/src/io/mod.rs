//! Reading and writing geometry files, chosen by extension.

pub mod atomic;
