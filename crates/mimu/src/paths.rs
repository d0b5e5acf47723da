//! Nothing a command reads is overwritten by what it writes: every `mimu` command that writes
//! files calls [`check_outputs`] with all its inputs and outputs first, before it opens or creates
//! anything.
//!
//! Files are compared by identity, not by spelling: `./x.csv`, `/abs/x.csv`, a symlink and a
//! hard link to it are the same file. An existing file is identified by its (device, inode) on
//! unix (by its canonical path elsewhere); an output that does not exist yet by its canonical
//! parent directory and its file name. Two outputs of one run that are the same file are
//! refused too. `-` (stdout or stdin) is never a file.
use std::path::{Path, PathBuf};

use crate::error::{Result, fail};

/// A file a command reads or writes, with the option that named it (for the message).
#[derive(Debug, Clone, Copy)]
pub struct Named<'a> {
    /// The option or argument that gave the path, e.g. `-o`, `--calib`, `LOG`.
    pub what: &'a str,
    /// The path as given.
    pub path: &'a Path,
}

impl<'a> Named<'a> {
    /// `path`, given by `what`.
    pub fn new(what: &'a str, path: &'a Path) -> Self {
        Named { what, path }
    }
}

/// The named paths of every `Some` in `paths`.
pub fn some<'a>(what: &'a str, paths: &'a Option<PathBuf>) -> Option<Named<'a>> {
    paths.as_deref().map(|p| Named::new(what, p))
}

/// What a path is, for comparing two.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Identity {
    /// An existing file: (device, inode) on unix.
    #[cfg(unix)]
    Inode(u64, u64),
    /// A canonical path: an existing file (not on unix), or an output not created yet
    /// (canonical parent + file name).
    Path(PathBuf),
}

fn is_stdio(path: &Path) -> bool {
    path.as_os_str() == "-"
}

/// The identity of an existing file, `None` if it does not exist (or cannot be read: the
/// command reports that itself when it opens it).
fn existing(path: &Path) -> Option<Identity> {
    let meta = std::fs::metadata(path).ok()?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        Some(Identity::Inode(meta.dev(), meta.ino()))
    }
    #[cfg(not(unix))]
    {
        drop(meta);
        std::fs::canonicalize(path).ok().map(Identity::Path)
    }
}

/// The identity an output will have: that of the existing file, or its canonical parent joined
/// with its name. A dangling symlink is followed to where the output would be created.
fn output_identity(path: &Path) -> Option<Identity> {
    if let Some(id) = existing(path) {
        return Some(id);
    }
    let mut target = path.to_path_buf();
    // a dangling symlink: File::create writes its target
    for _ in 0..32 {
        match std::fs::read_link(&target) {
            Ok(next) => {
                target = match target.parent() {
                    Some(dir) if next.is_relative() => dir.join(next),
                    _ => next,
                }
            }
            Err(_) => break,
        }
    }
    if let Some(id) = existing(&target) {
        return Some(id);
    }
    let name = target.file_name()?;
    let parent = match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let parent = std::fs::canonicalize(parent).ok()?;
    Some(Identity::Path(parent.join(name)))
}

/// Refuses a run whose outputs include one of its inputs, or the same file twice.
///
/// Call it at the top of a command's `run`, before anything is opened or created. The error is
/// one line naming both paths and the options that gave them.
pub fn check_outputs(inputs: &[Named], outputs: &[Named]) -> Result<()> {
    let inputs: Vec<(Named, Identity)> = inputs
        .iter()
        .filter(|n| !is_stdio(n.path))
        .filter_map(|n| existing(n.path).map(|id| (*n, id)))
        .collect();
    let mut seen: Vec<(Named, Identity)> = Vec::new();
    for out in outputs.iter().filter(|n| !is_stdio(n.path)) {
        let Some(id) = output_identity(out.path) else {
            // no parent directory: creating it fails with its own error
            continue;
        };
        if let Some((input, _)) = inputs.iter().find(|(_, i)| *i == id) {
            fail!(
                "{} {} is the input {} {} (the same file): refusing to overwrite an input",
                out.what,
                out.path.display(),
                input.what,
                input.path.display()
            );
        }
        if let Some((other, _)) = seen.iter().find(|(_, i)| *i == id) {
            fail!(
                "{} {} and {} {} are the same file: give each output its own file",
                other.what,
                other.path.display(),
                out.what,
                out.path.display()
            );
        }
        seen.push((*out, id));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("mimu-paths-{}-{name}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn the_same_file_by_another_spelling_is_refused() {
        let d = dir("spelling");
        let x = d.join("x.csv");
        std::fs::write(&x, "t\n").unwrap();
        let dotted = d.join(".").join("x.csv");
        let err = check_outputs(&[Named::new("LOG", &x)], &[Named::new("-o", &dotted)])
            .unwrap_err()
            .to_string();
        assert!(err.contains("-o") && err.contains("LOG"), "{err}");
        assert!(err.contains(&x.display().to_string()), "{err}");
        // another file is fine, and so is stdout
        let y = d.join("y.csv");
        check_outputs(
            &[Named::new("LOG", &x)],
            &[Named::new("-o", &y), Named::new("--json", Path::new("-"))],
        )
        .unwrap();
    }

    #[test]
    fn two_outputs_not_yet_created_that_are_one_file_are_refused() {
        let d = dir("outputs");
        let a = d.join("out.csv");
        let b = d.join("sub").join("..").join("out.csv");
        std::fs::create_dir_all(d.join("sub")).unwrap();
        let err = check_outputs(&[], &[Named::new("-o", &a), Named::new("--events", &b)])
            .unwrap_err()
            .to_string();
        assert!(err.contains("same file"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn a_dangling_symlink_output_is_where_it_points() {
        let d = dir("dangling");
        let target = d.join("target.csv");
        let link = d.join("link.csv");
        std::fs::remove_file(&link).ok();
        std::os::unix::fs::symlink("target.csv", &link).unwrap();
        let err = check_outputs(
            &[],
            &[Named::new("-o", &target), Named::new("--plot", &link)],
        )
        .unwrap_err()
        .to_string();
        assert!(err.contains("same file"), "{err}");
    }
}
