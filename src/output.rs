//! Writing results: every file goes to a temporary name beside its target and is renamed into
//! place, so an interrupted or failed run never leaves a half-written file.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// A file name's stem made from `name` (a case's, which a scenario may spell any way): ASCII
/// letters, digits, `-` and `_` kept, every other character `_`, so that no name can reach
/// outside its folder, hide as a dot file or carry markup into a page; an empty name is `_`.
pub fn safe_stem(name: &str) -> String {
    let stem: String = name
        .chars()
        .map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '_' { c } else { '_' })
        .collect();
    if stem.is_empty() { "_".into() } else { stem }
}

/// [`safe_stem`] of each name, in order, made unique (case-insensitively, for file systems that
/// fold case): a stem already given gets `-2`, `-3`, ... after it.
pub fn unique_stems<'a>(names: impl IntoIterator<Item = &'a str>) -> Vec<String> {
    let mut taken = std::collections::HashSet::new();
    names
        .into_iter()
        .map(|name| {
            let base = safe_stem(name);
            let stem = std::iter::once(base.clone())
                .chain((2..).map(|k| format!("{base}-{k}")))
                .find(|s| !taken.contains(&s.to_ascii_lowercase()))
                .expect("an unused suffix");
            taken.insert(stem.to_ascii_lowercase());
            stem
        })
        .collect()
}

/// Writes `bytes` to `path` atomically (rename within the same directory).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let io = |source| Error::Write { path: path.to_path_buf(), error: source };
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| io(std::io::Error::other("not a file name")))?;
    let tmp = dir.join(format!(".{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(io)
}

/// Writes several files as one set: all of them land, or none changes. Each goes to a temporary
/// name first ([`staging_path`]); then they are committed together ([`commit`]).
pub fn write_all_atomic(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut staged: Vec<(std::path::PathBuf, &Path)> = Vec::new();
    for &(path, bytes) in files {
        let tmp = staging_path(path)?;
        let written = (|| {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(bytes)?;
            f.sync_all()
        })();
        if let Err(source) = written {
            let _ = std::fs::remove_file(&tmp);
            discard(&staged);
            return Err(Error::Write { path: path.to_path_buf(), error: source });
        }
        staged.push((tmp, path));
    }
    commit(&staged)
}

fn side_path(path: &Path, tag: &str) -> Result<std::path::PathBuf> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let name = path.file_name().ok_or_else(|| Error::Write {
        path: path.to_path_buf(),
        error: std::io::Error::other("not a file name"),
    })?;
    Ok(dir.join(format!(".{}.{tag}-{}", name.to_string_lossy(), std::process::id())))
}

/// Where a file of a set is written before the set is committed: beside it, hidden, so that a
/// file too large to hold in memory can be streamed there.
pub fn staging_path(path: &Path) -> Result<std::path::PathBuf> {
    side_path(path, "tmp")
}

/// Removes staged files that will not be committed.
pub fn discard(staged: &[(std::path::PathBuf, &Path)]) {
    for (t, _) in staged {
        let _ = std::fs::remove_file(t);
    }
}

/// Renames staged files (`(staged, target)`, each written and synced) over their targets as
/// one set: the old files are moved aside and the new ones renamed in, and a failure on the way
/// puts the old ones back.
pub fn commit(staged: &[(std::path::PathBuf, &Path)]) -> Result<()> {
    let mut olds = Vec::new();
    for (_, path) in staged {
        olds.push(side_path(path, "old")?);
    }
    // (target, backup of what it held, if anything)
    let mut done: Vec<(&Path, Option<&std::path::PathBuf>)> = Vec::new();
    for ((tmp, path), old) in staged.iter().zip(&olds) {
        let had = path.exists();
        let moved = (|| {
            if had {
                std::fs::rename(path, old)?;
            }
            std::fs::rename(tmp, path).inspect_err(|_| {
                if had {
                    let _ = std::fs::rename(old, path);
                }
            })
        })();
        if let Err(source) = moved {
            for (target, backup) in done.iter().rev() {
                match backup {
                    Some(b) => drop(std::fs::rename(b, target)),
                    None => drop(std::fs::remove_file(target)),
                }
            }
            discard(staged);
            return Err(Error::Write { path: path.to_path_buf(), error: source });
        }
        done.push((path, had.then_some(old)));
    }
    for old in &olds {
        let _ = std::fs::remove_file(old);
    }
    Ok(())
}

/// Creates a directory and its parents; an existing one is kept as it is.
pub fn ensure_dir(dir: &Path) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Write { path: dir.to_path_buf(), error: source })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn case_names_become_safe_unique_file_stems() {
        let names = ["B1", "B1<img src=x>", "../../x/B1", "B1_img_src_x_", "", "b1", ".hidden"];
        let stems = unique_stems(names);
        assert_eq!(stems, ["B1", "B1_img_src_x_", "______x_B1", "B1_img_src_x_-2", "_", "b1-2", "_hidden"]);
        for s in &stems {
            assert!(s.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_'), "{s}");
        }
    }

    #[test]
    fn writes_and_leaves_no_temporary_file() {
        let dir = std::env::temp_dir().join(format!("gridnav-out-{}", std::process::id()));
        ensure_dir(&dir).unwrap();
        let target = dir.join("a.txt");
        write_atomic(&target, b"one").unwrap();
        write_atomic(&target, b"two").unwrap();
        assert_eq!(std::fs::read(&target).unwrap(), b"two");
        let names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(names.len(), 1, "{names:?}");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_set_of_files_lands_whole_or_not_at_all() {
        let dir = std::env::temp_dir().join(format!("gridnav-set-{}", std::process::id()));
        ensure_dir(&dir).unwrap();
        let (a, b) = (dir.join("m.yaml"), dir.join("m.pgm"));
        write_all_atomic(&[(&a, b"a1"), (&b, b"b1")]).unwrap();
        write_all_atomic(&[(&a, b"a2"), (&b, b"b2")]).unwrap();
        assert_eq!(
            (std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap()),
            (b"a2".to_vec(), b"b2".to_vec())
        );
        // The second target cannot be written (its folder does not exist): the first keeps what
        // it held.
        let blocked = dir.join("missing").join("m.pgm");
        let e = write_all_atomic(&[(&a, b"a3"), (&blocked, b"c")]).unwrap_err();
        assert!(e.to_string().contains("missing"), "{e}");
        assert_eq!(std::fs::read(&a).unwrap(), b"a2");
        let mut names: Vec<_> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name()).collect();
        names.sort();
        assert_eq!(names, ["m.pgm", "m.yaml"], "no temporary file left");
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_directory_is_an_error_naming_the_file() {
        let e = write_atomic(Path::new("/nonexistent-gridnav-dir/x.svg"), b"x").unwrap_err();
        assert!(e.to_string().contains("x.svg"), "{e}");
    }
}
