//! Writing results without harming anybody else's files.
//!
//! # The rules
//!
//! * Every directory rideheight writes into gets a manifest, [`MANIFEST`]
//!   (`.rideheight-output.json`), written last, that lists the files rideheight wrote there
//!   with their size and an FNV-1a 64-bit hash of their contents. A file is *rideheight's own*
//!   only while it is listed there and still has that size and hash: a file the user edited,
//!   replaced or added is somebody else's.
//! * A run writes into a private staging directory and moves its files into place only when
//!   everything succeeded, so a failed run leaves nothing behind (not even the parent
//!   directories it created).
//! * A directory that holds only rideheight's own files of earlier directory runs (or nothing)
//!   is replaced atomically: the old one is renamed away, the new one renamed into place, and
//!   only then are the old files deleted, one by one, by name.
//! * A directory holding anything else is refused, naming what is in the way, unless `force`
//!   is set; then each of the run's files is moved into place by a rename of its own (never
//!   a partial file), rideheight's own stale files are removed, and nobody else's file is
//!   removed or replaced. A foreign file with the name of one the run would write is refused
//!   even with `force`.
//! * The current directory and its ancestors are never swapped, only written into file by file
//!   (with the same rules).
//! * A single-file output ([`FileOutput`]) is written to a temporary name beside it and
//!   renamed over it; an existing file that rideheight did not write is refused unless
//!   `force` is set (the user named that very file); a directory in the way is always
//!   refused. The file is recorded in its directory's manifest.
//!
//! Refusals are [`io::Error`]s of kind [`io::ErrorKind::AlreadyExists`] carrying a
//! [`Refusal`] (see [`refusal`]), so that front ends can report them as bad input.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;
use std::fs;
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

/// The name of the manifest rideheight keeps in every directory it writes into.
pub const MANIFEST: &str = ".rideheight-output.json";

const MANIFEST_FORMAT: &str = "rideheight-output/1";

/// What a run found in the way, and refused to touch.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Refusal {
    /// The directory holds files rideheight did not write (and `force` was not given).
    Foreign {
        /// The directory.
        dir: PathBuf,
        /// What is in it (directories end in `/`).
        names: Vec<String>,
    },
    /// Files that the run would write exist and are not rideheight's (refused even with
    /// `force`).
    Collision {
        /// The directory.
        dir: PathBuf,
        /// The files.
        names: Vec<String>,
    },
    /// The destination of a directory output is not a directory.
    NotADirectory {
        /// The path.
        path: PathBuf,
    },
    /// The destination of a single-file output is a directory (or not a regular file).
    NotAFile {
        /// The path.
        path: PathBuf,
    },
    /// The destination of a single-file output exists and rideheight did not write it (and
    /// `force` was not given).
    ForeignFile {
        /// The path.
        path: PathBuf,
    },
    /// The destination is empty.
    Empty,
}

fn list(names: &[String]) -> String {
    const SHOWN: usize = 5;
    let mut s = names.iter().take(SHOWN).cloned().collect::<Vec<_>>().join(", ");
    if names.len() > SHOWN {
        s.push_str(&format!(" and {} more", names.len() - SHOWN));
    }
    s
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Foreign { dir, names } => write!(
                f,
                "{} holds {} that rideheight did not write ({}); nothing was written. Choose another directory, move {it} away, or pass --force to write rideheight's files beside {it} (nobody else's file is then removed or replaced)",
                dir.display(),
                if names.len() == 1 {
                    "an entry".to_string()
                } else {
                    format!("{} entries", names.len())
                },
                list(names),
                it = if names.len() == 1 { "it" } else { "them" },
            ),
            Self::Collision { dir, names } => write!(
                f,
                "{}: {} that this run would write {} not written by rideheight (or changed since); refusing to replace {}, even with --force. Move {} away or choose another directory",
                dir.display(),
                list(names),
                if names.len() == 1 {
                    "exists and was"
                } else {
                    "exist and were"
                },
                if names.len() == 1 { "it" } else { "them" },
                if names.len() == 1 { "it" } else { "them" },
            ),
            Self::NotADirectory { path } => write!(
                f,
                "{} exists and is not a directory; refusing to replace it",
                path.display()
            ),
            Self::NotAFile { path } => write!(
                f,
                "{} exists and is not a regular file; refusing to replace it",
                path.display()
            ),
            Self::ForeignFile { path } => write!(
                f,
                "{} exists and rideheight did not write it (or it was changed since); nothing was written. Choose another name, or pass --force to replace it",
                path.display()
            ),
            Self::Empty => f.write_str("the path is empty"),
        }
    }
}

impl std::error::Error for Refusal {}

impl From<Refusal> for io::Error {
    fn from(r: Refusal) -> Self {
        io::Error::new(io::ErrorKind::AlreadyExists, r)
    }
}

/// The [`Refusal`] inside an I/O error, if it is one.
pub fn refusal(e: &io::Error) -> Option<&Refusal> {
    e.get_ref().and_then(|i| i.downcast_ref::<Refusal>())
}

/// FNV-1a, 64 bits.
#[derive(Clone, Copy)]
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
    fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    fn hex(self) -> String {
        format!("{:016x}", self.0)
    }
}

fn hash_file(path: &Path) -> io::Result<(u64, String)> {
    let mut f = fs::File::open(path)?;
    let mut h = Fnv::new();
    let mut buf = vec![0u8; 1 << 16];
    let mut n = 0u64;
    loop {
        let k = f.read(&mut buf)?;
        if k == 0 {
            break;
        }
        h.update(&buf[..k]);
        n += k as u64;
    }
    Ok((n, h.hex()))
}

/// One file rideheight wrote.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq, Eq)]
struct Entry {
    bytes: u64,
    fnv1a64: String,
    /// Written by a single-file output (kept when a directory run replaces the directory's
    /// other files).
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    single: bool,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Manifest {
    format: String,
    written_by: String,
    note: String,
    files: BTreeMap<String, Entry>,
}

impl Manifest {
    fn new(files: BTreeMap<String, Entry>) -> Self {
        Self {
            format: MANIFEST_FORMAT.into(),
            written_by: format!("rideheight {}", env!("CARGO_PKG_VERSION")),
            note: "The files rideheight wrote here. It replaces or removes only these, and only while they are unchanged; delete this file to make rideheight treat them as yours.".into(),
            files,
        }
    }

    /// The manifest of `dir`: `Ok(None)` if there is none, `Err(())` if there is one that is
    /// not rideheight's (unreadable, or another format).
    fn read(dir: &Path) -> Result<Option<Self>, ()> {
        let p = dir.join(MANIFEST);
        match fs::symlink_metadata(&p) {
            Err(_) => Ok(None),
            Ok(m) if !m.is_file() => Err(()),
            Ok(_) => {
                let text = fs::read_to_string(&p).map_err(|_| ())?;
                let m: Self = serde_json::from_str(&text).map_err(|_| ())?;
                if m.format == MANIFEST_FORMAT {
                    Ok(Some(m))
                } else {
                    Err(())
                }
            }
        }
    }

    /// Writes the manifest into `dir` (temporary name, then rename).
    fn write(&self, dir: &Path) -> io::Result<()> {
        let tmp = dir.join(unique(".rideheight-output", "json.partial"));
        let text = serde_json::to_string_pretty(self).expect("serializable") + "\n";
        let r = fs::write(&tmp, text).and_then(|_| fs::rename(&tmp, dir.join(MANIFEST)));
        if r.is_err() {
            let _ = fs::remove_file(&tmp);
        }
        r
    }
}

/// A name no other process or call uses: `{stem}.{pid}-{n}.{ext}`.
fn unique(stem: &str, ext: &str) -> String {
    static N: AtomicU64 = AtomicU64::new(0);
    let nanos = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.subsec_nanos());
    format!(
        "{stem}.{}-{}-{nanos}.{ext}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    )
}

/// What a directory holds, sorted by ownership.
struct Survey {
    /// rideheight's own files (listed and unchanged), with their entries.
    own: BTreeMap<String, Entry>,
    /// Everything else (directories end in `/`).
    foreign: Vec<String>,
}

fn survey(dir: &Path, skip: Option<&str>) -> io::Result<Survey> {
    let manifest = Manifest::read(dir);
    let listed = match &manifest {
        Ok(Some(m)) => m.files.clone(),
        _ => BTreeMap::new(),
    };
    let mut own = BTreeMap::new();
    let mut foreign = Vec::new();
    for e in fs::read_dir(dir)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        if Some(name.as_str()) == skip {
            continue;
        }
        if name == MANIFEST && manifest.is_ok() {
            continue;
        }
        let ty = e.file_type()?;
        if ty.is_file()
            && let Some(entry) = listed.get(&name)
            && hash_file(&e.path()).is_ok_and(|(n, h)| n == entry.bytes && h == entry.fnv1a64)
        {
            own.insert(name, entry.clone());
            continue;
        }
        foreign.push(if ty.is_dir() { format!("{name}/") } else { name });
    }
    foreign.sort();
    Ok(Survey { own, foreign })
}

/// Whether `dir` is the current directory or one of its ancestors (never swapped away).
fn holds_cwd(dir: &Path) -> bool {
    match (
        std::env::current_dir().and_then(fs::canonicalize),
        fs::canonicalize(dir),
    ) {
        (Ok(cwd), Ok(d)) => cwd.starts_with(d),
        _ => true,
    }
}

/// Creates `dir` and its missing ancestors; returns those it created, deepest first.
fn create_dirs(dir: &Path) -> io::Result<Vec<PathBuf>> {
    let mut missing = Vec::new();
    let mut p = dir.to_path_buf();
    while !p.as_os_str().is_empty() && fs::symlink_metadata(&p).is_err() {
        missing.push(p.clone());
        match p.parent() {
            Some(q) => p = q.to_path_buf(),
            None => break,
        }
    }
    let mut made = Vec::new();
    for d in missing.iter().rev() {
        match fs::create_dir(d) {
            Ok(()) => made.push(d.clone()),
            Err(e) if e.kind() == io::ErrorKind::AlreadyExists => {}
            Err(e) => {
                remove_made(&made);
                return Err(e);
            }
        }
    }
    made.reverse();
    Ok(made)
}

/// Removes the (empty) directories `create_dirs` made, deepest first.
fn remove_made(made: &[PathBuf]) {
    for d in made {
        let _ = fs::remove_dir(d);
    }
}

fn parent_of(p: &Path) -> PathBuf {
    p.parent()
        .filter(|q| !q.as_os_str().is_empty())
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Moves `src` to `dst` (same directory tree): a rename, or where that cannot work (another
/// file system) a copy to a temporary name beside `dst` and a rename.
fn move_file(src: &Path, dst: &Path) -> io::Result<()> {
    if fs::rename(src, dst).is_ok() {
        return Ok(());
    }
    let name = dst
        .file_name()
        .map_or("file".into(), |n| n.to_string_lossy().into_owned());
    let tmp = parent_of(dst).join(unique(&format!(".{name}"), "partial"));
    let r = fs::copy(src, &tmp).and_then(|_| fs::rename(&tmp, dst));
    if r.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    r?;
    let _ = fs::remove_file(src);
    Ok(())
}

/// The files of a finished staging directory, with their entries (the manifest excluded).
fn staged_files(staged: &Path) -> io::Result<BTreeMap<String, Entry>> {
    let mut files = BTreeMap::new();
    for e in fs::read_dir(staged)? {
        let e = e?;
        let name = e.file_name().to_string_lossy().into_owned();
        if name == MANIFEST {
            continue;
        }
        if !e.file_type()?.is_file() {
            return Err(io::Error::other(format!(
                "{} in the results is not a file (results are flat)",
                e.path().display()
            )));
        }
        let (bytes, fnv1a64) = hash_file(&e.path())?;
        files.insert(
            name,
            Entry {
                bytes,
                fnv1a64,
                single: false,
            },
        );
    }
    Ok(files)
}

/// Checks whether a directory output may go to `dest` (nothing is written): refuses a
/// destination that is not a directory, and one holding anything rideheight did not write
/// unless `force`.
pub fn check_dir(dest: &Path, force: bool) -> io::Result<()> {
    if dest.as_os_str().is_empty() {
        return Err(Refusal::Empty.into());
    }
    match fs::metadata(dest) {
        Err(e) if e.kind() == io::ErrorKind::NotFound || e.kind() == io::ErrorKind::NotADirectory => {
            // The first existing ancestor must be a directory.
            let mut p = parent_of(dest);
            loop {
                match fs::metadata(&p) {
                    Ok(m) if m.is_dir() => return Ok(()),
                    Ok(_) => return Err(Refusal::NotADirectory { path: p }.into()),
                    Err(_) => match p.parent() {
                        Some(q) if !q.as_os_str().is_empty() => p = q.to_path_buf(),
                        _ => return Ok(()),
                    },
                }
            }
        }
        Err(e) => Err(e),
        Ok(m) if !m.is_dir() => Err(Refusal::NotADirectory {
            path: dest.to_path_buf(),
        }
        .into()),
        Ok(_) => {
            let s = survey(dest, None)?;
            if !s.foreign.is_empty() && !force {
                return Err(Refusal::Foreign {
                    dir: dest.to_path_buf(),
                    names: s.foreign,
                }
                .into());
            }
            Ok(())
        }
    }
}

/// Moves the finished files of `staged` (a directory only this process wrote) to `dest`
/// under the rules of the module docs; returns `dest`. `staged` is consumed (moved into
/// place, or emptied).
fn install(staged: &Path, dest: &Path, force: bool, skip: Option<&str>) -> io::Result<PathBuf> {
    let files = staged_files(staged)?;
    let meta = fs::symlink_metadata(dest);
    if let Err(e) = &meta
        && e.kind() == io::ErrorKind::NotFound
    {
        // Fresh: the staging directory becomes the destination.
        Manifest::new(files.clone()).write(staged)?;
        match fs::rename(staged, dest) {
            Ok(()) => return Ok(dest.to_path_buf()),
            // Someone created it meanwhile: go through the checks below.
            Err(_) if fs::symlink_metadata(dest).is_ok() => {}
            Err(e) => return Err(e),
        }
    }
    let m = fs::metadata(dest)?;
    if !m.is_dir() {
        return Err(Refusal::NotADirectory {
            path: dest.to_path_buf(),
        }
        .into());
    }
    let old = survey(dest, skip)?;
    let collisions: Vec<String> = files
        .keys()
        .filter(|n| {
            old.foreign
                .iter()
                .any(|f| f == *n || f.strip_suffix('/') == Some(n.as_str()))
        })
        .cloned()
        .collect();
    if !collisions.is_empty() {
        return Err(Refusal::Collision {
            dir: dest.to_path_buf(),
            names: collisions,
        }
        .into());
    }
    if !old.foreign.is_empty() && !force {
        return Err(Refusal::Foreign {
            dir: dest.to_path_buf(),
            names: old.foreign,
        }
        .into());
    }
    let is_link = fs::symlink_metadata(dest).is_ok_and(|m| m.file_type().is_symlink());
    let keeps_singles = old.own.values().any(|e| e.single);
    let swap = old.foreign.is_empty() && !keeps_singles && !is_link && !holds_cwd(dest);
    // Atomic replace of a directory that is entirely rideheight's; where the directory
    // cannot be renamed (a mount point, a parent we may not write), file by file below.
    let name = dest
        .file_name()
        .map_or("results".into(), |n| n.to_string_lossy().into_owned());
    let aside = parent_of(dest).join(unique(&format!(".{name}"), "old"));
    if swap && Manifest::new(files.clone()).write(staged).is_ok() && fs::rename(dest, &aside).is_ok() {
        if let Err(e) = fs::rename(staged, dest) {
            let _ = fs::rename(&aside, dest);
            return Err(e);
        }
        // Delete the old files by name (only those verified as ours), then the directory
        // if nothing else appeared in it meanwhile.
        for n in old.own.keys() {
            let _ = fs::remove_file(aside.join(n));
        }
        let _ = fs::remove_file(aside.join(MANIFEST));
        let _ = fs::remove_dir(&aside);
        return Ok(dest.to_path_buf());
    }
    // File by file: each file renamed into place, rideheight's stale files removed, the
    // manifest last.
    let mut record: BTreeMap<String, Entry> = old
        .own
        .iter()
        .filter(|(n, e)| e.single && !files.contains_key(*n))
        .map(|(n, e)| (n.clone(), e.clone()))
        .collect();
    for (n, e) in &files {
        move_file(&staged.join(n), &dest.join(n))?;
        record.insert(n.clone(), e.clone());
    }
    for (n, e) in &old.own {
        if !e.single && !files.contains_key(n) {
            let _ = fs::remove_file(dest.join(n));
        }
    }
    Manifest::new(record).write(dest)?;
    let _ = fs::remove_file(staged.join(MANIFEST));
    let _ = fs::remove_dir(staged);
    Ok(dest.to_path_buf())
}

/// A directory of results being written: files go into a private staging directory, and
/// [`OutputDir::commit`] moves them to the destination under the rules of the module docs.
pub struct OutputDir {
    tmp: PathBuf,
    dest: PathBuf,
    force: bool,
    made: Vec<PathBuf>,
    done: bool,
}

impl OutputDir {
    /// Starts writing results destined for `dest` (refusing, at commit, to replace anything
    /// rideheight did not write).
    pub fn create(dest: &Path) -> io::Result<Self> {
        Self::create_with(dest, false)
    }

    /// Starts writing results destined for `dest`; with `force`, into a directory that holds
    /// other files too (they are left alone).
    pub fn create_with(dest: &Path, force: bool) -> io::Result<Self> {
        check_dir(dest, force)?;
        let parent = parent_of(dest);
        let made = create_dirs(&parent)?;
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "results".into());
        // Beside the destination (so that it can be renamed into place), or inside it where
        // it has no usable parent (`.`, `/`).
        let base = if dest.file_name().is_some() {
            parent
        } else {
            dest.to_path_buf()
        };
        let tmp = base.join(unique(&format!(".{name}"), "partial"));
        if let Err(e) = fs::create_dir(&tmp) {
            remove_made(&made);
            return Err(e);
        }
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            force,
            made,
            done: false,
        })
    }

    /// Path of a file inside the directory being written.
    pub fn path(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// Writes a text file.
    pub fn write(&self, name: &str, contents: &str) -> io::Result<()> {
        fs::write(self.path(name), contents)
    }

    /// Moves the finished files into place; returns the destination.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        let inside = self.dest.file_name().is_none();
        let skip = self.tmp.file_name().map(|n| n.to_string_lossy().into_owned());
        let r = install(&self.tmp, &self.dest, self.force, skip.as_deref().filter(|_| inside));
        if r.is_ok() {
            self.done = true;
        }
        r
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if fs::symlink_metadata(&self.tmp).is_ok() {
            // Only this process wrote here (a fresh, uniquely named directory).
            let _ = fs::remove_dir_all(&self.tmp);
        }
        if !self.done {
            remove_made(&self.made);
        }
    }
}

/// Where a front end sends a directory output: the path, and whether `--force` was given.
#[derive(Clone, Debug)]
pub struct Destination {
    /// The directory.
    pub path: PathBuf,
    /// Write beside files rideheight did not write (never replacing or removing them).
    pub force: bool,
}

impl Destination {
    /// A destination.
    pub fn new(path: impl Into<PathBuf>, force: bool) -> Self {
        Self {
            path: path.into(),
            force,
        }
    }

    /// Checks, before any work, that the results may go there (nothing is written).
    pub fn check(&self) -> io::Result<()> {
        check_dir(&self.path, self.force)
    }

    /// Runs `write` with a fresh path in a private staging directory beside the destination
    /// (for writers that take a plain path and commit there, such as
    /// [`crate::report::write_study`]), then installs what it wrote at the destination under
    /// the rules of the module docs. Returns the path `write` returned, mapped from the
    /// staged directory to the destination. On any failure nothing is left behind.
    pub fn write_via<E>(&self, write: impl FnOnce(&Path) -> Result<PathBuf, E>) -> Result<PathBuf, ViaError<E>> {
        check_dir(&self.path, self.force).map_err(ViaError::Install)?;
        let parent = parent_of(&self.path);
        let made = create_dirs(&parent).map_err(ViaError::Install)?;
        let inside = self.path.file_name().is_none();
        let base = if inside { self.path.clone() } else { parent };
        let name = self
            .path
            .file_name()
            .map_or("results".into(), |n| n.to_string_lossy().into_owned());
        let stage_name = unique(&format!(".{name}"), "staging");
        let stage = base.join(&stage_name);
        if let Err(e) = fs::create_dir(&stage) {
            remove_made(&made);
            return Err(ViaError::Install(e));
        }
        let inner = stage.join(&name);
        let cleanup = |ok: bool| {
            let _ = fs::remove_dir_all(&stage);
            if !ok {
                remove_made(&made);
            }
        };
        let value = match write(&inner) {
            Ok(v) => v,
            Err(e) => {
                cleanup(false);
                return Err(ViaError::Write(e));
            }
        };
        match install(&inner, &self.path, self.force, inside.then_some(stage_name.as_str())) {
            Ok(dest) => {
                cleanup(true);
                Ok(match value.strip_prefix(&inner) {
                    Ok(rel) if rel.as_os_str().is_empty() => dest,
                    Ok(rel) => dest.join(rel),
                    Err(_) => value,
                })
            }
            Err(e) => {
                cleanup(false);
                Err(ViaError::Install(e))
            }
        }
    }
}

/// Why [`Destination::write_via`] failed.
#[derive(Debug)]
pub enum ViaError<E> {
    /// The writer failed (nothing was installed).
    Write(E),
    /// Installing the results failed or was refused (see [`refusal`]); nothing was
    /// installed.
    Install(io::Error),
}

/// A single file being written (a CSV or JSON result, a car file): written to a temporary
/// name beside the destination and renamed over it by [`FileOutput::commit`].
pub struct FileOutput {
    tmp: PathBuf,
    dest: PathBuf,
    force: bool,
    file: Option<io::BufWriter<fs::File>>,
    hash: Fnv,
    bytes: u64,
    made: Vec<PathBuf>,
    done: bool,
}

/// Whether `path` is a file rideheight wrote (listed, unchanged, in its directory's
/// manifest).
pub fn is_own_file(path: &Path) -> bool {
    let (Some(name), dir) = (path.file_name(), parent_of(path)) else {
        return false;
    };
    let name = name.to_string_lossy();
    match Manifest::read(&dir) {
        Ok(Some(m)) => m.files.get(name.as_ref()).is_some_and(|e| {
            fs::symlink_metadata(path).is_ok_and(|md| md.is_file())
                && hash_file(path).is_ok_and(|(n, h)| n == e.bytes && h == e.fnv1a64)
        }),
        _ => false,
    }
}

/// Checks, before any work, that a single-file output may go to `path` (nothing is
/// written).
pub fn check_file(path: &Path, force: bool) -> io::Result<()> {
    if path.as_os_str().is_empty() || path.file_name().is_none() {
        return Err(Refusal::NotAFile {
            path: path.to_path_buf(),
        }
        .into());
    }
    match fs::symlink_metadata(path) {
        Err(e) if e.kind() == io::ErrorKind::NotFound || e.kind() == io::ErrorKind::NotADirectory => {
            let mut p = parent_of(path);
            loop {
                match fs::metadata(&p) {
                    Ok(m) if m.is_dir() => return Ok(()),
                    Ok(_) => return Err(Refusal::NotADirectory { path: p }.into()),
                    Err(_) => match p.parent() {
                        Some(q) if !q.as_os_str().is_empty() => p = q.to_path_buf(),
                        _ => return Ok(()),
                    },
                }
            }
        }
        Err(e) => Err(e),
        Ok(m) if !m.is_file() => Err(Refusal::NotAFile {
            path: path.to_path_buf(),
        }
        .into()),
        Ok(_) if force || is_own_file(path) => Ok(()),
        Ok(_) => Err(Refusal::ForeignFile {
            path: path.to_path_buf(),
        }
        .into()),
    }
}

impl FileOutput {
    /// Starts writing `dest`; refuses an existing file rideheight did not write unless
    /// `force`.
    pub fn create(dest: &Path, force: bool) -> io::Result<Self> {
        check_file(dest, force)?;
        let dir = parent_of(dest);
        let made = create_dirs(&dir)?;
        let name = dest.file_name().expect("checked").to_string_lossy().into_owned();
        let tmp = dir.join(unique(&format!(".{name}"), "partial"));
        let file = match fs::OpenOptions::new().write(true).create_new(true).open(&tmp) {
            Ok(f) => f,
            Err(e) => {
                remove_made(&made);
                return Err(e);
            }
        };
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            force,
            file: Some(io::BufWriter::with_capacity(1 << 20, file)),
            hash: Fnv::new(),
            bytes: 0,
            made,
            done: false,
        })
    }

    /// Writes the whole file at once.
    pub fn write_all_to(dest: &Path, force: bool, contents: &str) -> io::Result<PathBuf> {
        let mut f = Self::create(dest, force)?;
        f.write_all(contents.as_bytes())?;
        f.commit()
    }

    /// Renames the finished file into place and records it in its directory's manifest.
    pub fn commit(mut self) -> io::Result<PathBuf> {
        let file = self.file.take().expect("not yet committed");
        file.into_inner().map_err(|e| e.into_error())?.sync_all()?;
        // Checked again: the destination may have appeared since.
        check_file(&self.dest, self.force)?;
        let dir = parent_of(&self.dest);
        fs::rename(&self.tmp, &self.dest)?;
        self.done = true;
        let name = self.dest.file_name().expect("checked").to_string_lossy().into_owned();
        // Record the file as rideheight's (unless the directory's manifest is not
        // rideheight's to rewrite).
        if let Ok(m) = Manifest::read(&dir) {
            let mut files = m.map(|m| m.files).unwrap_or_default();
            files.insert(
                name,
                Entry {
                    bytes: self.bytes,
                    fnv1a64: self.hash.hex(),
                    single: true,
                },
            );
            // Drop entries whose files are gone.
            files.retain(|n, _| fs::symlink_metadata(dir.join(n)).is_ok());
            let _ = Manifest::new(files).write(&dir);
        }
        Ok(self.dest.clone())
    }
}

impl Write for FileOutput {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        let n = self.file.as_mut().expect("not yet committed").write(buf)?;
        self.hash.update(&buf[..n]);
        self.bytes += n as u64;
        Ok(n)
    }
    fn flush(&mut self) -> io::Result<()> {
        self.file.as_mut().expect("not yet committed").flush()
    }
}

impl Drop for FileOutput {
    fn drop(&mut self) {
        if !self.done {
            self.file = None;
            let _ = fs::remove_file(&self.tmp);
            remove_made(&self.made);
        }
    }
}

/// One CSV line of numbers, as [`csv`] writes them.
pub fn csv_line(row: &[f64], out: &mut String) {
    use std::fmt::Write as _;
    for (i, v) in row.iter().enumerate() {
        if i > 0 {
            out.push(',');
        }
        let _ = write!(out, "{v:.10e}");
    }
    out.push('\n');
}

/// A CSV document built column by column.
pub fn csv(header: &[String], rows: impl Iterator<Item = Vec<f64>>) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        csv_line(&r, &mut s);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        v.sort();
        v
    }

    fn run(dest: &Path, force: bool, files: &[(&str, &str)]) -> io::Result<PathBuf> {
        let out = OutputDir::create_with(dest, force)?;
        for (n, t) in files {
            out.write(n, t)?;
        }
        out.commit()
    }

    #[test]
    fn own_directory_is_replaced_and_stale_files_go() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("r");
        run(&dest, false, &[("a.csv", "1"), ("b.csv", "2")]).unwrap();
        assert_eq!(names(&dest), [MANIFEST, "a.csv", "b.csv"]);
        run(&dest, false, &[("a.csv", "3")]).unwrap();
        assert_eq!(names(&dest), [MANIFEST, "a.csv"]);
        assert_eq!(fs::read_to_string(dest.join("a.csv")).unwrap(), "3");
        // Nothing left beside it.
        assert_eq!(names(d.path()), ["r"]);
    }

    #[test]
    fn foreign_files_are_refused_then_kept_with_force() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("r");
        fs::create_dir(&dest).unwrap();
        fs::write(dest.join("thesis.tex"), "mine").unwrap();
        let e = run(&dest, false, &[("a.csv", "1")]).unwrap_err();
        assert!(matches!(refusal(&e), Some(Refusal::Foreign { names, .. }) if names == &["thesis.tex"]));
        assert_eq!(names(&dest), ["thesis.tex"]);
        assert_eq!(names(d.path()), ["r"]);
        run(&dest, true, &[("a.csv", "1"), ("b.csv", "2")]).unwrap();
        assert_eq!(names(&dest), [MANIFEST, "a.csv", "b.csv", "thesis.tex"]);
        // Again with force: ours replaced, stale ours removed, theirs kept.
        run(&dest, true, &[("a.csv", "9")]).unwrap();
        assert_eq!(names(&dest), [MANIFEST, "a.csv", "thesis.tex"]);
        assert_eq!(fs::read_to_string(dest.join("thesis.tex")).unwrap(), "mine");
        // Without force it is still refused.
        assert!(run(&dest, false, &[("a.csv", "1")]).is_err());
    }

    #[test]
    fn a_changed_file_is_no_longer_ours_and_a_name_clash_is_refused_even_with_force() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("r");
        run(&dest, false, &[("a.csv", "1"), ("b.csv", "2")]).unwrap();
        fs::write(dest.join("a.csv"), "edited by hand").unwrap();
        let e = run(&dest, false, &[("a.csv", "3")]).unwrap_err();
        assert!(matches!(refusal(&e), Some(Refusal::Foreign { .. })), "{e}");
        let e = run(&dest, true, &[("a.csv", "3")]).unwrap_err();
        assert!(
            matches!(refusal(&e), Some(Refusal::Collision { names, .. }) if names == &["a.csv"]),
            "{e}"
        );
        assert_eq!(fs::read_to_string(dest.join("a.csv")).unwrap(), "edited by hand");
        assert_eq!(fs::read_to_string(dest.join("b.csv")).unwrap(), "2");
        assert_eq!(names(d.path()), ["r"]);
    }

    #[test]
    fn a_file_in_the_way_and_missing_parents() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("f");
        fs::write(&f, "x").unwrap();
        let e = run(&f, true, &[("a", "1")]).unwrap_err();
        assert!(matches!(refusal(&e), Some(Refusal::NotADirectory { .. })));
        // Parents are created, and removed again when the run fails.
        let deep = d.path().join("x/y/z");
        let out = OutputDir::create(&deep).unwrap();
        out.write("a", "1").unwrap();
        drop(out);
        assert_eq!(names(d.path()), ["f"]);
        run(&deep, false, &[("a", "1")]).unwrap();
        assert!(deep.join("a").exists());
    }

    #[test]
    fn single_files() {
        let d = tempfile::tempdir().unwrap();
        let f = d.path().join("run.csv");
        FileOutput::write_all_to(&f, false, "1\n").unwrap();
        assert!(is_own_file(&f));
        FileOutput::write_all_to(&f, false, "2\n").unwrap();
        assert_eq!(fs::read_to_string(&f).unwrap(), "2\n");
        let mine = d.path().join("mine.csv");
        fs::write(&mine, "data").unwrap();
        let e = FileOutput::write_all_to(&mine, false, "x").unwrap_err();
        assert!(matches!(refusal(&e), Some(Refusal::ForeignFile { .. })));
        assert_eq!(fs::read_to_string(&mine).unwrap(), "data");
        FileOutput::write_all_to(&mine, true, "x").unwrap();
        assert_eq!(fs::read_to_string(&mine).unwrap(), "x");
        let e = FileOutput::write_all_to(d.path(), true, "x").unwrap_err();
        assert!(refusal(&e).is_some());
        // An unfinished file leaves nothing.
        let mut g = FileOutput::create(&d.path().join("g.csv"), false).unwrap();
        g.write_all(b"half").unwrap();
        drop(g);
        assert_eq!(names(d.path()), [MANIFEST, "mine.csv", "run.csv"]);
        // A directory run into this folder keeps the single files (they are not its own).
        fs::remove_file(&mine).unwrap();
        run(d.path(), false, &[("a.csv", "1")]).unwrap();
        assert_eq!(names(d.path()), [MANIFEST, "a.csv", "run.csv"]);
    }

    #[test]
    fn write_via_installs_what_a_plain_writer_committed() {
        let d = tempfile::tempdir().unwrap();
        let dest = d.path().join("r");
        fs::create_dir(&dest).unwrap();
        fs::write(dest.join("notes.txt"), "mine").unwrap();
        let plain = |p: &Path| -> io::Result<PathBuf> {
            let o = OutputDir::create(p)?;
            o.write("report.html", "<p>")?;
            Ok(o.commit()?.join("report.html"))
        };
        assert!(Destination::new(&dest, false).write_via(plain).is_err());
        let p = Destination::new(&dest, true).write_via(plain).unwrap();
        assert_eq!(p, dest.join("report.html"));
        assert_eq!(names(&dest), [MANIFEST, "notes.txt", "report.html"]);
        assert_eq!(names(d.path()), ["r"]);
    }
}
