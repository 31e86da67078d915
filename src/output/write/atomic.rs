//! Files that appear whole or not at all, and what an interrupted process must remove: a
//! temporary file beside the target renamed over it, a token unique to this process for the
//! temporary names, and the paths a SIGINT or SIGTERM handler removes (`place` installs it).

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicI32, Ordering};
use std::sync::{Mutex, OnceLock};

/// Calls `fill` on a buffered temporary file beside `path`, syncs it, then renames it to `path`.
/// On any error the temporary file is removed and `path` is left as it was. The buffer matters:
/// polars writes a Parquet file in pieces of a few bytes (11,780 `write` calls for one aircraft's
/// consolidated tables before it).
pub fn write_atomically(
    path: &Path,
    fill: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir)?;
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("out");
    let tmp = dir.join(format!(".{name}.tmp-{}", token()));
    let result = (|| {
        let mut file = std::io::BufWriter::with_capacity(1 << 20, std::fs::File::create(&tmp)?);
        fill(&mut file)?;
        let file = file.into_inner().map_err(|e| e.into_error())?;
        file.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// This process's token: host, pid and 64 random bits, unique across hosts and containers that
/// share a folder (two containers may both be pid 1).
pub fn token() -> &'static str {
    static TOKEN: OnceLock<String> = OnceLock::new();
    TOKEN.get_or_init(|| {
        let host: String =
            hostname().chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' { c } else { '_' }).take(32).collect();
        format!("{host}-{}-{:016x}", std::process::id(), fastrand::u64(..))
    })
}

/// The host part of a process token (`<host>-<pid>-<random>`, the host possibly holding '-').
fn token_host(token: &str) -> &str {
    token.rsplitn(3, '-').nth(2).unwrap_or("")
}

/// Whether a process token names this host.
pub(super) fn same_host(token: &str) -> bool {
    token_host(token) == token_host(self::token())
}

/// Whether `p` (not followed if a symlink) was last changed more than `age` ago.
pub(super) fn older_than(p: &Path, age: std::time::Duration) -> bool {
    std::fs::symlink_metadata(p)
        .and_then(|m| m.modified())
        .ok()
        .and_then(|t| std::time::SystemTime::now().duration_since(t).ok())
        .is_some_and(|d| d > age)
}

/// A temporary file a dead process left in `dir` (`.<name>.tmp-<host>-<pid>-<bits>`, from
/// `write_atomically` or a recording) is removed: one of this host whose process is gone and
/// that has not changed for a minute, or any untouched for an hour (a kill -9 runs no cleanup).
pub fn clear_dead_temporaries(dir: &Path) {
    use std::time::Duration;
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(owner) = name.strip_prefix('.').and_then(|n| n.rsplit_once(".tmp-")).map(|(_, t)| t) else {
            continue;
        };
        // host-pid-bits.
        let mut parts = owner.rsplitn(3, '-');
        let (Some(bits), Some(pid), Some(_)) = (parts.next(), parts.next(), parts.next()) else { continue };
        let Ok(pid) = pid.parse::<i32>() else { continue };
        if bits.len() != 16 || !bits.chars().all(|c| c.is_ascii_hexdigit()) || owner == token() {
            continue;
        }
        let path = e.path();
        let dead_here = same_host(owner) && pid > 0 && !alive(pid) && older_than(&path, Duration::from_secs(60));
        if (dead_here || older_than(&path, Duration::from_secs(3600))) && e.file_type().is_ok_and(|t| t.is_file()) {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

/// Whether a process of this pid namespace is alive (signal 0 reaches it, or it is another
/// user's).
fn alive(pid: i32) -> bool {
    // SAFETY: signal 0 checks for the process only; nothing is sent.
    let r = unsafe { libc::kill(pid, 0) };
    r == 0 || std::io::Error::last_os_error().raw_os_error() != Some(libc::ESRCH)
}

fn hostname() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: the buffer is valid for its length; gethostname NUL-terminates within it or truncates.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    if ok && end > 0 {
        String::from_utf8_lossy(&buf[..end]).into_owned()
    } else {
        "host".into()
    }
}

/// Paths removed if the process is interrupted.
static CLEANUP: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());
/// The signal that interrupted the run, 0 if none.
static SIGNAL: AtomicI32 = AtomicI32::new(0);

/// Registers a path (folder or file) to remove if the process is interrupted.
pub fn register(p: &Path) {
    if let Ok(mut v) = CLEANUP.lock() {
        v.push(p.to_path_buf());
    }
}

/// Forgets a registered path (it was moved into place or removed).
pub fn unregister(p: &Path) {
    if let Ok(mut v) = CLEANUP.lock() {
        v.retain(|q| q != p);
    }
}

/// Whether SIGINT or SIGTERM has arrived (long loops stop early).
pub fn interrupted() -> bool {
    SIGNAL.load(Ordering::SeqCst) != 0
}

/// The exit code of an interrupted run, 128 + the signal (None if not interrupted): whichever
/// thread exits first, the handler's or the main one unwinding the run, exits with it.
pub fn interrupted_exit_code() -> Option<u8> {
    match SIGNAL.load(Ordering::SeqCst) {
        0 => None,
        sig => u8::try_from(128 + sig).ok(),
    }
}

/// Records the signal that interrupted the run (the handler's first act).
pub(super) fn note_signal(sig: i32) {
    SIGNAL.store(sig, Ordering::SeqCst);
}

/// The paths registered for removal now.
pub(super) fn registered() -> Vec<PathBuf> {
    CLEANUP.lock().map(|v| v.clone()).unwrap_or_default()
}
