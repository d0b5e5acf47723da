//! Nothing a command reads is overwritten by what it writes: every `mimu` command that writes
//! files calls [`check_outputs`] with all its inputs and outputs first, before it opens or creates
//! anything.
//!
//! Files are compared by identity, not by spelling: `./x.csv`, `/abs/x.csv`, a symlink and a
//! hard link to it are the same file. An existing file is identified by its (device, inode) on
//! unix (by its canonical path elsewhere); an output that does not exist yet by its canonical
//! parent directory and its file name. Two outputs of one run that are the same file are
//! refused too. `-` (stdout or stdin) is never a file.
//!
//! A command with several outputs writes them all or none through [`Staged`]: each is written
//! to a temporary file beside it, and only when every one is complete are they all renamed
//! into place.
use std::path::{Path, PathBuf};

use crate::error::{Error, Result, fail};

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
    // a dangling symlink: File::create writes its target
    let target = link_target(path);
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

/// The file a write to `path` reaches: `path` itself, or where its chain of symlinks ends
/// (up to 32 links), as `File::create` follows it.
fn link_target(path: &Path) -> PathBuf {
    let mut target = path.to_path_buf();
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
    target
}

/// An error naming `path` when the folder a write to it would create its file in (beside
/// `path`, or beside the end of its symlinks) does not exist.
pub fn check_output_folder(path: &Path) -> Result<()> {
    let dest = link_target(path);
    if let Some(dir) = dest.parent().filter(|d| !d.as_os_str().is_empty())
        && !dir.is_dir()
    {
        fail!(
            "{}: the folder {} does not exist",
            path.display(),
            dir.display()
        );
    }
    Ok(())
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

/// Outputs written all or none. Each output's content goes first to a temporary file beside
/// it, `STEM.mimu-partial.EXT` (the extension kept, so a writer that picks its format by the
/// extension, like the plots, writes the right one; never an existing file), and
/// [`Staged::commit`] renames them all into place. If an output cannot be staged, or one
/// rename fails, the temporary files and the outputs already renamed are removed, so no output
/// of the set is left; dropping a `Staged` without committing removes its temporary files.
///
/// An output that is a symlink is written where it points, as a plain write would. An output
/// that is a directory is refused when it is staged, before anything is renamed.
///
/// # Examples
/// ```
/// let dir = std::env::temp_dir().join(format!("mimu-staged-doc-{}", std::process::id()));
/// std::fs::create_dir_all(&dir).unwrap();
/// let mut out = mimu::paths::Staged::new();
/// out.write(&dir.join("a.json"), "{}\n").unwrap();
/// let plot = out.path_for(&dir.join("p.svg")).unwrap(); // render to this path
/// assert_eq!(plot.extension().unwrap(), "svg");
/// std::fs::write(&plot, "<svg/>").unwrap();
/// assert!(!dir.join("a.json").exists());
/// out.commit().unwrap();
/// assert!(dir.join("a.json").exists() && dir.join("p.svg").exists());
/// # std::fs::remove_dir_all(&dir).unwrap();
/// ```
#[derive(Debug, Default)]
pub struct Staged {
    /// Per output: the path as given (for messages), where it goes, its temporary file.
    files: Vec<(PathBuf, PathBuf, PathBuf)>,
}

impl Staged {
    /// No outputs yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new, empty temporary file for the output `path`: write its content there (by path),
    /// then [`commit`](Self::commit). Fails, leaving nothing new behind, if `path` is a
    /// directory or the file cannot be created (no such folder, no permission).
    pub fn path_for(&mut self, path: &Path) -> Result<PathBuf> {
        let dest = link_target(path);
        if dest.is_dir() {
            fail!("writing {}: a directory is in its place", path.display());
        }
        check_output_folder(path)?;
        let stem = dest
            .file_stem()
            .map_or("out".into(), |s| s.to_string_lossy().into_owned());
        let ext = dest
            .extension()
            .map(|e| format!(".{}", e.to_string_lossy()))
            .unwrap_or_default();
        for k in 1..=100 {
            let tag = if k == 1 {
                String::new()
            } else {
                format!("-{k}")
            };
            let temp = dest.with_file_name(format!("{stem}.mimu-partial{tag}{ext}"));
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&temp)
            {
                Ok(_) => {
                    self.files.push((path.to_path_buf(), dest, temp.clone()));
                    return Ok(temp);
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => continue,
                Err(e) => fail!("writing {}: {e}", path.display()),
            }
        }
        fail!(
            "writing {}: no free name for its temporary file beside it",
            path.display()
        )
    }

    /// Stages `contents` as the output `path`.
    pub fn write(&mut self, path: &Path, contents: impl AsRef<[u8]>) -> Result<()> {
        let temp = self.path_for(path)?;
        std::fs::write(&temp, contents)
            .map_err(|e| Error::invalid(format!("writing {}: {e}", path.display())))
    }

    /// Renames every staged output into place, or, on the first failure, removes the outputs
    /// already renamed and every temporary file.
    pub fn commit(mut self) -> Result<()> {
        let files = std::mem::take(&mut self.files);
        for (k, (given, dest, temp)) in files.iter().enumerate() {
            if let Err(e) = std::fs::rename(temp, dest) {
                for (_, done, _) in &files[..k] {
                    let _ = std::fs::remove_file(done);
                }
                for (_, _, left) in &files[k..] {
                    let _ = std::fs::remove_file(left);
                }
                fail!("writing {}: {e}", given.display());
            }
        }
        Ok(())
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (_, _, temp) in &self.files {
            let _ = std::fs::remove_file(temp);
        }
    }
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

    #[test]
    fn nothing_is_left_when_an_output_fails() {
        let d = dir("staged");
        let good = d.join("a.yaml");
        let plot = d.join("p.svg");
        // the second cannot be created (no such folder): the first is not left
        let mut out = Staged::new();
        out.write(&good, "a").unwrap();
        assert!(
            out.write(&d.join("no-such-dir").join("b.yaml"), "b")
                .is_err()
        );
        drop(out);
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
        // a directory in the place of one is refused before anything is renamed
        let blocked = d.join("c.yaml");
        std::fs::create_dir(&blocked).unwrap();
        let mut out = Staged::new();
        out.write(&good, "a").unwrap();
        let err = out.write(&blocked, "c").unwrap_err().to_string();
        assert!(err.contains("c.yaml") && err.contains("directory"), "{err}");
        drop(out);
        assert!(!good.exists() && blocked.is_dir());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        // a rename that fails (the directory appears after staging) removes the outputs
        // already renamed and the temporary files
        std::fs::remove_dir(&blocked).unwrap();
        let mut out = Staged::new();
        out.write(&good, "a").unwrap();
        let temp = out.path_for(&plot).unwrap();
        assert_eq!(temp.extension().unwrap(), "svg");
        out.write(&blocked, "c").unwrap();
        std::fs::create_dir(&blocked).unwrap();
        assert!(out.commit().is_err());
        assert!(!good.exists() && !plot.exists() && blocked.is_dir());
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 1);
        std::fs::remove_dir(&blocked).unwrap();
        // a temporary name that is taken is never overwritten
        std::fs::write(d.join("a.mimu-partial.yaml"), "mine").unwrap();
        let mut out = Staged::new();
        out.write(&good, "a").unwrap();
        out.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&good).unwrap(), "a");
        assert_eq!(
            std::fs::read_to_string(d.join("a.mimu-partial.yaml")).unwrap(),
            "mine"
        );
        assert_eq!(std::fs::read_dir(&d).unwrap().count(), 2);
    }

    #[cfg(unix)]
    #[test]
    fn a_staged_symlink_output_is_written_where_it_points() {
        let d = dir("staged-link");
        let link = d.join("link.json");
        std::fs::remove_file(&link).ok();
        std::os::unix::fs::symlink("target.json", &link).unwrap();
        let mut out = Staged::new();
        out.write(&link, "x").unwrap();
        out.commit().unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().is_symlink());
        assert_eq!(std::fs::read_to_string(d.join("target.json")).unwrap(), "x");
    }
}
