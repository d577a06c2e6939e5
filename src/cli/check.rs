//! `sdf-vao check`: validate scene files, every error located.

use std::path::PathBuf;

use super::Failure;

/// Each scene parsed and validated, without baking its noise (`scene::ValidateOnly`): two
/// 4096² maps of 12 octaves took 5.4 s to bake for a check that needs none of it.
pub(crate) fn check(paths: &[PathBuf]) -> Result<(), Failure> {
    let mut bad = 0;
    for p in paths {
        match sdf_vao::files::load_scene_with_progress(p, &sdf_vao::scene::ValidateOnly)
            .map_err(|e| Failure::input(e.to_string()))
        {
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
