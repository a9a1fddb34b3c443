//! Output files written atomically (temporary file + rename), stdout streaming,
//! and the progress bar.

use std::fs::File;
use std::io::{BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};

use anyhow::Context;

/// A temporary path next to `path` (same directory, so the rename is atomic).
fn temp_for(path: &Path) -> PathBuf {
    let name = path.file_name().map(|n| n.to_string_lossy().to_string()).unwrap_or_else(|| "out".into());
    let ext = path.extension().map(|e| e.to_string_lossy().to_string()).unwrap_or_default();
    // keep the extension: some writers choose the format from it
    path.with_file_name(format!(".{name}.{}.tmp.{ext}", std::process::id()))
}

/// Where a table goes: standard output, or a file that appears only when complete.
pub enum Sink {
    /// Standard output.
    Stdout(BufWriter<std::io::Stdout>),
    /// A temporary file, renamed to `path` by [`Sink::commit`]; removed if dropped uncommitted.
    File { out: Option<BufWriter<File>>, tmp: PathBuf, path: PathBuf },
}

impl Sink {
    /// Standard output if `path` is `None`.
    pub fn open(path: Option<&Path>) -> anyhow::Result<Sink> {
        match path {
            None => Ok(Sink::Stdout(BufWriter::new(std::io::stdout()))),
            Some(p) => {
                let tmp = temp_for(p);
                let f = File::create(&tmp).with_context(|| format!("--out {}: cannot create the file", p.display()))?;
                Ok(Sink::File { out: Some(BufWriter::new(f)), tmp, path: p.to_path_buf() })
            }
        }
    }

    /// Flush and, for a file, move it into place.
    pub fn commit(mut self) -> anyhow::Result<()> {
        match &mut self {
            Sink::Stdout(w) => w.flush().context("writing to standard output"),
            Sink::File { out, tmp, path } => {
                let w = out.take().expect("committed once");
                w.into_inner()
                    .map_err(|e| e.into_error())
                    .and_then(|f| f.sync_all())
                    .with_context(|| format!("writing {}", path.display()))?;
                std::fs::rename(&*tmp, &*path)
                    .with_context(|| format!("--out {}: cannot move the finished file into place", path.display()))
            }
        }
    }
}

impl Drop for Sink {
    fn drop(&mut self) {
        if let Sink::File { out: Some(_), tmp, .. } = self {
            let _ = std::fs::remove_file(tmp);
        }
    }
}

impl Write for Sink {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match self {
            Sink::Stdout(w) => w.write(buf),
            Sink::File { out, .. } => out.as_mut().expect("open").write(buf),
        }
    }
    fn flush(&mut self) -> std::io::Result<()> {
        match self {
            Sink::Stdout(w) => w.flush(),
            Sink::File { out, .. } => out.as_mut().expect("open").flush(),
        }
    }
}

/// Write `path` by letting `fill` write a temporary file, then renaming it.
pub fn write_atomically(path: &Path, fill: impl FnOnce(&Path) -> anyhow::Result<()>) -> anyhow::Result<()> {
    let tmp = temp_for(path);
    match fill(&tmp) {
        Ok(()) => std::fs::rename(&tmp, path).with_context(|| format!("cannot move {} into place", path.display())),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e.context(format!("writing {}", path.display())))
        }
    }
}

/// A progress bar on standard error, only when it is a terminal.
pub fn progress(total: u64) -> Option<indicatif::ProgressBar> {
    if !std::io::stderr().is_terminal() || total < 10_000 {
        return None;
    }
    let bar = indicatif::ProgressBar::new(total);
    if let Ok(style) = indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} points, {eta} left") {
        bar.set_style(style);
    }
    Some(bar)
}

/// Check up front that `path` (given with `flag`) names a file in an existing
/// directory with one of the extensions `exts`.
pub fn check_path(flag: &str, path: &Path, exts: &[&str]) -> anyhow::Result<()> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
    if !exts.contains(&ext) {
        let list = exts.iter().map(|e| format!(".{e}")).collect::<Vec<_>>().join(" or ");
        return Err(super::usage(format!("{flag} {}: expected a {list} file name", path.display())));
    }
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(super::usage(format!("{flag} {}: the directory {} does not exist", path.display(), dir.display())));
    }
    Ok(())
}

/// [`check_path`] for a figure (`.svg` or `.png`).
pub fn check_figure_path(flag: &str, path: &Path) -> anyhow::Result<()> {
    check_path(flag, path, &["svg", "png"])
}
