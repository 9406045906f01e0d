//! Writing results: a run writes into a temporary sibling directory and renames it into place
//! only when everything succeeded, so a failed run never leaves half-written results.

use std::fs;
use std::path::{Path, PathBuf};

/// A directory being written.
pub struct OutputDir {
    tmp: PathBuf,
    dest: PathBuf,
    done: bool,
}

impl OutputDir {
    /// Starts writing results destined for `dest`.
    pub fn create(dest: &Path) -> std::io::Result<Self> {
        let parent = dest
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .map(Path::to_path_buf)
            .unwrap_or_else(|| PathBuf::from("."));
        fs::create_dir_all(&parent)?;
        let name = dest
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "results".into());
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            fs::remove_dir_all(&tmp)?;
        }
        fs::create_dir_all(&tmp)?;
        Ok(Self {
            tmp,
            dest: dest.to_path_buf(),
            done: false,
        })
    }

    /// Path of a file inside the directory being written.
    pub fn path(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// Writes a text file.
    pub fn write(&self, name: &str, contents: &str) -> std::io::Result<()> {
        fs::write(self.path(name), contents)
    }

    /// Moves the finished directory into place (replacing an older one).
    pub fn commit(mut self) -> std::io::Result<PathBuf> {
        if self.dest.exists() {
            fs::remove_dir_all(&self.dest)?;
        }
        fs::rename(&self.tmp, &self.dest)?;
        self.done = true;
        Ok(self.dest.clone())
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.done {
            let _ = fs::remove_dir_all(&self.tmp);
        }
    }
}

/// A CSV document built column by column.
pub fn csv(header: &[String], rows: impl Iterator<Item = Vec<f64>>) -> String {
    let mut s = header.join(",");
    s.push('\n');
    for r in rows {
        let line: Vec<String> = r.iter().map(|v| format!("{v:.10e}")).collect();
        s.push_str(&line.join(","));
        s.push('\n');
    }
    s
}
