//! Output folders the tool can prove it wrote.
//!
//! A bag folder (of `record`, or a job of `campaign`) is written under a
//! temporary name beside its final one, `.NAME.partial-HOST-PID`, which
//! holds a marker ([`PARTIAL_MARKER`]: who writes it, for what) from its
//! first byte on. When the folder is complete its manifest
//! ([`MANIFEST`]: every file with its size and CRC-32) is written into it,
//! the marker removed, and the folder renamed to `NAME` in one step: a
//! folder named `NAME` is complete or absent, never half-written.
//!
//! The tool deletes only what it can prove it wrote: a complete folder
//! whose files are exactly those of its manifest, with their sizes and
//! checksums, or a partial folder whose marker names the same purpose and
//! a process of this host that is gone (killed), holding nothing but the
//! files a bag folder holds. Anything else is refused with its path.

use std::io::Read;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The manifest of a complete folder.
pub const MANIFEST: &str = "rotor-rig-manifest.json";
/// The marker of a folder being written.
pub const PARTIAL_MARKER: &str = "rotor-rig-partial.json";
/// The largest manifest or marker read back: 64 kB (a job's holds four
/// entries, a few hundred bytes).
const MAX_RECORD_BYTES: u64 = 64 << 10;

/// One file of a complete folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Its name in the folder.
    pub name: String,
    /// Its size.
    pub bytes: u64,
    /// CRC-32 (IEEE) of its bytes, hex.
    pub crc32: String,
}

/// The manifest entries of a finished bag's files, as its writer wrote
/// them ([`Partial::commit`]).
pub fn written_entries(summary: &ros2_glue::bag::BagSummary) -> Vec<FileEntry> {
    summary
        .files
        .iter()
        .filter_map(|f| {
            Some(FileEntry {
                name: f.path.file_name()?.to_str()?.to_string(),
                bytes: f.bytes,
                crc32: format!("{:08x}", f.crc32),
            })
        })
        .collect()
}

/// What a complete folder holds and for what it was written.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Manifest {
    /// What wrote it: `record …` or `campaign ID job I`.
    pub purpose: String,
    /// Every file but the manifest, by name.
    pub files: Vec<FileEntry>,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
struct PartialMarker {
    purpose: String,
    host: String,
    pid: u32,
}

/// This machine's name (partial folders name the host whose process
/// writes them, so that a shared file system's other hosts leave them
/// alone).
fn host() -> String {
    rotor_model::input_file::read_input_file_limited(Path::new("/proc/sys/kernel/hostname"), 256)
        .map(|s| s.trim().to_string())
        .ok()
        .filter(|s| !s.is_empty() && !s.contains(['/', '\\']))
        .unwrap_or_else(|| "localhost".to_string())
}

fn process_alive(pid: u32) -> bool {
    pid == std::process::id() || Path::new(&format!("/proc/{pid}")).exists()
}

fn crc32_of(path: &Path) -> Result<(u64, String), String> {
    let err = |e: std::io::Error| format!("{}: {e}", path.display());
    let mut file = std::fs::File::open(path).map_err(err)?;
    let mut hasher = crc32fast::Hasher::new();
    let mut buf = vec![0_u8; 1 << 16];
    let mut bytes = 0_u64;
    loop {
        let n = file.read(&mut buf).map_err(err)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
        bytes += n as u64;
    }
    Ok((bytes, format!("{:08x}", hasher.finalize())))
}

fn read_json<T: for<'de> Deserialize<'de>>(path: &Path) -> Result<T, String> {
    let text = rotor_model::input_file::read_input_file_limited(path, MAX_RECORD_BYTES)
        .map_err(|e| format!("{}: {e}", path.display()))?;
    serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))
}

fn io_err(path: &Path) -> impl Fn(std::io::Error) -> String + '_ {
    move |e| {
        if e.kind() == std::io::ErrorKind::StorageFull {
            format!("{}: no space left on the device (ENOSPC)", path.display())
        } else {
            format!("{}: {e}", path.display())
        }
    }
}

/// The names in `dir`.
fn names_in(dir: &Path) -> Result<Vec<String>, String> {
    let mut names = Vec::new();
    for entry in std::fs::read_dir(dir).map_err(io_err(dir))? {
        let entry = entry.map_err(io_err(dir))?;
        names.push(entry.file_name().to_string_lossy().into_owned());
    }
    names.sort();
    Ok(names)
}

/// What the final path of a folder holds.
#[derive(Debug)]
pub enum Final {
    /// Nothing.
    Absent,
    /// A complete folder written for this purpose, its files checked by
    /// size (checksums are checked before anything is deleted).
    Complete(Manifest),
}

/// The state of `dir` for `purpose`: absent, complete, or refused
/// (someone else's, or changed since) with the path and the reason.
pub fn final_state(dir: &Path, purpose: &str) -> Result<Final, String> {
    let meta = match std::fs::symlink_metadata(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Final::Absent),
        Err(e) => return Err(io_err(dir)(e)),
        Ok(m) => m,
    };
    let refuse = |why: String| Err(format!("{}: {why}; it is left as it is", dir.display()));
    if !meta.is_dir() {
        return refuse("exists and is not a folder".into());
    }
    let manifest_path = dir.join(MANIFEST);
    if !manifest_path.exists() {
        return refuse(format!(
            "exists and has no {MANIFEST}: this tool did not write it"
        ));
    }
    let manifest: Manifest = read_json(&manifest_path)?;
    if manifest.purpose != purpose {
        return refuse(format!(
            "was written for `{}`, not for `{purpose}`",
            manifest.purpose
        ));
    }
    for name in names_in(dir)? {
        if name != MANIFEST && !manifest.files.iter().any(|f| f.name == name) {
            return refuse(format!("holds `{name}`, which this tool did not write"));
        }
    }
    for f in &manifest.files {
        let path = dir.join(&f.name);
        match std::fs::metadata(&path) {
            Ok(m) if m.is_file() && m.len() == f.bytes => {}
            Ok(m) => {
                return refuse(format!(
                    "`{}` is {} bytes, its manifest says {}: changed since it was written",
                    f.name,
                    m.len(),
                    f.bytes
                ))
            }
            Err(_) => return refuse(format!("`{}` of its manifest is missing", f.name)),
        }
    }
    Ok(Final::Complete(manifest))
}

/// Remove a complete folder of `purpose` after checking every file's
/// checksum against its manifest; anything else is refused.
pub fn remove_complete(dir: &Path, purpose: &str) -> Result<(), String> {
    let Final::Complete(manifest) = final_state(dir, purpose)? else {
        return Ok(());
    };
    for f in &manifest.files {
        let (_, crc) = crc32_of(&dir.join(&f.name))?;
        if crc != f.crc32 {
            return Err(format!(
                "{}: `{}` has CRC-32 {crc}, its manifest says {}: changed since it was written; it is left as it is",
                dir.display(),
                f.name,
                f.crc32
            ));
        }
    }
    for f in &manifest.files {
        let path = dir.join(&f.name);
        std::fs::remove_file(&path).map_err(io_err(&path))?;
    }
    let manifest_path = dir.join(MANIFEST);
    std::fs::remove_file(&manifest_path).map_err(io_err(&manifest_path))?;
    // Fails (and says so) if anything appeared meanwhile.
    std::fs::remove_dir(dir).map_err(io_err(dir))
}

/// A folder being written: `.NAME.partial-HOST-PID` beside `NAME`.
#[derive(Debug)]
pub struct Partial {
    /// The temporary folder.
    pub dir: PathBuf,
    /// The final folder.
    pub target: PathBuf,
    purpose: String,
}

fn partial_prefix(name: &str) -> String {
    format!(".{name}.partial-")
}

/// The final folder's name.
fn name_of(target: &Path) -> Result<&str, String> {
    target
        .file_name()
        .and_then(|n| n.to_str())
        .filter(|n| !n.is_empty() && *n != "..")
        .ok_or_else(|| format!("{}: needs a folder name", target.display()))
}

fn parent_of(target: &Path) -> &Path {
    match target.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The files a bag folder of name `name` holds, besides the marker and the
/// manifest: only these are deleted from a partial folder.
fn bag_files(name: &str) -> [String; 3] {
    [
        format!("{name}_0.mcap"),
        "metadata.yaml".to_string(),
        "labels.yaml".to_string(),
    ]
}

impl Partial {
    /// Start the temporary folder of `target` (its parents created) with
    /// its marker, before anything else is written in it.
    pub fn begin(target: &Path, purpose: &str) -> Result<Self, String> {
        let name = name_of(target)?;
        let parent = parent_of(target);
        std::fs::create_dir_all(parent).map_err(io_err(parent))?;
        let host = host();
        let pid = std::process::id();
        let dir = target.with_file_name(format!("{}{host}-{pid}", partial_prefix(name)));
        if dir.exists() {
            // Ours (this process): an earlier attempt that failed.
            remove_partial(&dir, name)?;
        }
        std::fs::create_dir(&dir).map_err(io_err(&dir))?;
        let marker = PartialMarker {
            purpose: purpose.to_string(),
            host,
            pid,
        };
        let path = dir.join(PARTIAL_MARKER);
        let text = serde_json::to_string(&marker).map_err(|e| e.to_string())?;
        std::fs::write(&path, text).map_err(io_err(&path))?;
        Ok(Self {
            dir,
            target: target.to_path_buf(),
            purpose: purpose.to_string(),
        })
    }

    /// Write the manifest of every file in the folder, sync every file,
    /// then rename the folder into place. The files in `written` were
    /// written and synced by their writer, with the size and CRC-32 it
    /// wrote: they are neither read back (if the size on disk agrees) nor
    /// synced again. `Ok(false)` when the target appeared meanwhile,
    /// complete, for the same purpose (a concurrent run of the same job):
    /// this copy is removed and the other kept.
    pub fn commit(self, written: &[FileEntry]) -> Result<bool, String> {
        let manifest = self.write_manifest(written)?;
        self.publish(manifest)
    }

    /// The first half of [`Self::commit`]: write the manifest and sync it
    /// with every file not in `written`. The folder keeps its marker and
    /// temporary name until [`Self::publish`], so a crash before that
    /// leaves a partial folder, whatever is synced: this half may run
    /// while the writer's own syncs still run.
    pub fn write_manifest(&self, written: &[FileEntry]) -> Result<Manifest, String> {
        let mut files = Vec::new();
        let mut unsynced = vec![MANIFEST.to_string()];
        for name in names_in(&self.dir)? {
            if name == PARTIAL_MARKER {
                continue;
            }
            let path = self.dir.join(&name);
            let known = written.iter().find(|w| w.name == name).filter(|w| {
                std::fs::metadata(&path).is_ok_and(|m| m.is_file() && m.len() == w.bytes)
            });
            let (bytes, crc32) = match known {
                Some(w) => (w.bytes, w.crc32.clone()),
                None => {
                    unsynced.push(name.clone());
                    crc32_of(&path)?
                }
            };
            files.push(FileEntry { name, bytes, crc32 });
        }
        let manifest = Manifest {
            purpose: self.purpose.clone(),
            files,
        };
        let path = self.dir.join(MANIFEST);
        let text = serde_json::to_string_pretty(&manifest).map_err(|e| e.to_string())?;
        std::fs::write(&path, text.as_bytes()).map_err(io_err(&path))?;
        sync_files(&self.dir, &unsynced)?;
        Ok(manifest)
    }

    /// The second half of [`Self::commit`], once every file of the folder
    /// is synced (by [`Self::write_manifest`] and by their writers): drop
    /// the marker and rename the folder into place.
    pub fn publish(self, manifest: Manifest) -> Result<bool, String> {
        let marker = self.dir.join(PARTIAL_MARKER);
        std::fs::remove_file(&marker).map_err(io_err(&marker))?;
        match std::fs::rename(&self.dir, &self.target) {
            Ok(()) => {
                // The rename survives a crash only once the folder that
                // holds it is synced too.
                sync_folder(self.target.parent().unwrap_or(Path::new(".")))?;
                Ok(true)
            }
            Err(e) => {
                if let Ok(Final::Complete(_)) = final_state(&self.target, &self.purpose) {
                    remove_all_listed(&self.dir, &manifest)?;
                    Ok(false)
                } else {
                    Err(format!(
                        "{} -> {}: {e}",
                        self.dir.display(),
                        self.target.display()
                    ))
                }
            }
        }
    }

    /// Remove the folder (a run that failed: nothing in it is worth
    /// keeping, and it is ours).
    pub fn discard(self) -> Result<(), String> {
        remove_partial(&self.dir, name_of(&self.target)?)
    }
}

/// Make a folder's entries durable (a file renamed into it or out of it).
fn sync_folder(dir: &Path) -> Result<(), String> {
    let dir = if dir.as_os_str().is_empty() {
        Path::new(".")
    } else {
        dir
    };
    std::fs::File::open(dir)
        .and_then(|f| f.sync_all())
        .map_err(io_err(dir))
}

/// Make the files `names` of `dir` durable, each synced by a thread of
/// its own so that their waits for the disk overlap.
fn sync_files(dir: &Path, names: &[String]) -> Result<(), String> {
    let sync = |name: &String| {
        let path = dir.join(name);
        std::fs::File::open(&path)
            .and_then(|f| f.sync_all())
            .map_err(io_err(&path))
    };
    std::thread::scope(|s| {
        let syncs: Vec<_> = names.iter().map(|n| s.spawn(move || sync(n))).collect();
        syncs
            .into_iter()
            .map(|t| {
                t.join()
                    .unwrap_or_else(|_| Err("a sync thread panicked".into()))
            })
            .collect::<Result<Vec<()>, String>>()
    })?;
    Ok(())
}

fn remove_all_listed(dir: &Path, manifest: &Manifest) -> Result<(), String> {
    for f in &manifest.files {
        let path = dir.join(&f.name);
        std::fs::remove_file(&path).map_err(io_err(&path))?;
    }
    let path = dir.join(MANIFEST);
    std::fs::remove_file(&path).map_err(io_err(&path))?;
    std::fs::remove_dir(dir).map_err(io_err(dir))
}

/// Remove a partial folder of bag `name` holding only a bag folder's files
/// (and the marker or manifest).
fn remove_partial(dir: &Path, name: &str) -> Result<(), String> {
    let known = bag_files(name);
    for n in names_in(dir)? {
        if n != PARTIAL_MARKER && n != MANIFEST && !known.contains(&n) {
            return Err(format!(
                "{}: holds `{n}`, which this tool did not write; it is left as it is",
                dir.display()
            ));
        }
    }
    for n in names_in(dir)? {
        let path = dir.join(&n);
        std::fs::remove_file(&path).map_err(io_err(&path))?;
    }
    std::fs::remove_dir(dir).map_err(io_err(dir))
}

/// The names of the bags in `parent` that have partial folders (one scan
/// of the folder, so that a campaign of many jobs does not read its folder
/// once per job).
pub fn names_with_partials(parent: &Path) -> Result<std::collections::BTreeSet<String>, String> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(Default::default());
    };
    let mut names = std::collections::BTreeSet::new();
    for entry in entries {
        let entry = entry.map_err(io_err(parent))?;
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if let Some((name, _)) = file_name
            .strip_prefix('.')
            .and_then(|rest| rest.split_once(".partial-"))
        {
            names.insert(name.to_string());
        }
    }
    Ok(names)
}

/// Remove the partial folders of `target` that a killed process of this
/// host left for the same purpose; one line each saying what it held
/// (an MCAP cut short: no summary, but mcap's stream reader recovers its
/// complete records). Partial folders of live processes, other hosts or
/// other purposes are left alone.
pub fn clean_stale(target: &Path, purpose: &str) -> Result<Vec<String>, String> {
    let name = name_of(target)?;
    let parent = parent_of(target);
    let prefix = partial_prefix(name);
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(Vec::new());
    };
    let host = host();
    let mut notes = Vec::new();
    for entry in entries {
        let entry = entry.map_err(io_err(parent))?;
        let file_name = entry.file_name().to_string_lossy().into_owned();
        if !file_name.starts_with(&prefix) {
            continue;
        }
        let dir = target.with_file_name(&file_name);
        let Ok(marker) = read_json::<PartialMarker>(&dir.join(PARTIAL_MARKER)) else {
            continue;
        };
        if marker.purpose != purpose || marker.host != host || process_alive(marker.pid) {
            continue;
        }
        let mcap = dir.join(format!("{name}_0.mcap"));
        let mcap_bytes = std::fs::metadata(&mcap).map_or(0, |m| m.len());
        let closed = dir.join("metadata.yaml").exists();
        remove_partial(&dir, name)?;
        notes.push(format!(
            "removed {} of an interrupted run (pid {}, gone): its MCAP of {mcap_bytes} bytes {}; rerunning it",
            dir.display(),
            marker.pid,
            if closed {
                "was closed (summary and metadata.yaml)"
            } else {
                "had no summary (the process was killed; mcap's stream reader recovers its complete records)"
            }
        ));
    }
    Ok(notes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crc32_is_the_ieee_check_value() {
        // The CRC-32 (IEEE 802.3) check value of "123456789" is cbf43926.
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("f");
        std::fs::write(&p, "123456789").unwrap();
        assert_eq!(crc32_of(&p).unwrap(), (9, "cbf43926".to_string()));
    }

    #[test]
    fn a_committed_folder_is_complete_and_removable_and_a_changed_one_is_refused() {
        let root = tempfile::tempdir().unwrap();
        let target = root.path().join("bag");
        let p = Partial::begin(&target, "test").unwrap();
        std::fs::write(p.dir.join("bag_0.mcap"), "data").unwrap();
        assert!(p.commit(&[]).unwrap());
        assert!(matches!(
            final_state(&target, "test").unwrap(),
            Final::Complete(_)
        ));
        assert!(final_state(&target, "other").is_err());
        std::fs::write(target.join("bag_0.mcap"), "dat4").unwrap();
        let e = remove_complete(&target, "test").unwrap_err();
        assert!(e.contains("CRC-32"), "{e}");
        std::fs::write(target.join("bag_0.mcap"), "data").unwrap();
        std::fs::write(target.join("important.dat"), "mine").unwrap();
        let e = remove_complete(&target, "test").unwrap_err();
        assert!(e.contains("important.dat"), "{e}");
        std::fs::remove_file(target.join("important.dat")).unwrap();
        remove_complete(&target, "test").unwrap();
        assert!(!target.exists());
    }
}
