//! `sdf-vao check`: validate scene files, every error located.

use std::path::PathBuf;

use super::{Failure, load};

pub(crate) fn check(paths: &[PathBuf]) -> Result<(), Failure> {
    let mut bad = 0;
    for p in paths {
        match load(p) {
            Ok(_) => println!("{}: ok", p.display()),
            Err(f) => {
                eprintln!("{}", f.message);
                bad += 1;
            }
        }
    }
    if bad > 0 {
        return Err(Failure::input(""));
    }
    Ok(())
}
