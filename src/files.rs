//! Files in trees that other people made: plans, reference trees, result directories and the
//! output of external codes travel as clones and archives, so they are as untrusted as scene
//! files.
//!
//! Three rules, each written once here and used wherever bilayer touches such a tree:
//! - **No write through a link.** Every file bilayer creates, appends to, truncates or locks is
//!   opened with `O_NOFOLLOW` ([`open_for_write`]), after checking that its directory is not a
//!   link either; every directory bilayer creates or writes into inside a tree it was given is
//!   made or checked by [`ensure_dir`]. A link where bilayer writes is an error naming the path
//!   ([`LINK_REFUSED`]). The directory a user names on the command line may itself be reached
//!   through links (their choice); what bilayer creates below it may not.
//! - **Every read is bounded.** [`read_bounded`] refuses what is not a regular file (a FIFO, a
//!   device such as `/dev/zero`, a directory) without blocking on it, and a file larger than the
//!   bound its caller states, before anything is allocated.
//! - **What is echoed is printable.** [`printable`] turns the control characters of text read
//!   from a file (ESC, OSC, BEL, ...) and the Unicode bidirectional overrides into visible
//!   escapes before it reaches a terminal.
//!
//! The functions return [`std::io::Error`]s whose message does not repeat the path, so that a
//! caller's error, which names the path, does not say it twice.

use std::borrow::Cow;
use std::fs::{File, OpenOptions};
use std::io::{self, Read};
use std::path::Path;

/// The message of the error for a link where bilayer writes.
pub const LINK_REFUSED: &str =
    "is a symbolic link, and bilayer writes through no link: remove the link (or choose another directory) and run again";

/// How [`open_for_write`] opens a file.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum WriteMode {
    /// Create or truncate, write only.
    Truncate,
    /// Create if missing, append.
    Append,
    /// Create if missing, read and write, keep the contents (for locks).
    ReadWriteKeep,
    /// Create; fail if anything (a file or a link) is already there.
    CreateNew,
}

fn link_error() -> io::Error {
    io::Error::new(io::ErrorKind::InvalidInput, LINK_REFUSED)
}

/// Whether `path` itself (not what it points to) is a symbolic link.
pub fn is_link(path: &Path) -> bool {
    path.symlink_metadata()
        .map(|m| m.file_type().is_symlink())
        .unwrap_or(false)
}

/// Errors if `path` is a symbolic link (nothing if it is missing or anything else).
pub fn refuse_link(path: &Path) -> io::Result<()> {
    if is_link(path) {
        return Err(link_error());
    }
    Ok(())
}

/// The directory holding `path` (`.` for a bare name).
fn parent_of(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Makes sure `dir` is a directory that is not a link, creating it (and missing parents) if
/// needed. A missing parent is created; an existing parent is left as it is (it may be the
/// user's own, reached through links), but `dir` itself must not be a link.
pub fn ensure_dir(dir: &Path) -> io::Result<()> {
    match dir.symlink_metadata() {
        Ok(meta) if meta.file_type().is_symlink() => Err(link_error()),
        Ok(meta) if meta.is_dir() => Ok(()),
        Ok(_) => Err(io::Error::new(
            io::ErrorKind::AlreadyExists,
            "exists and is not a directory: move it away and run again",
        )),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            if let Some(parent) = dir.parent().filter(|p| !p.as_os_str().is_empty()) {
                if parent.symlink_metadata().is_err() {
                    ensure_dir(parent)?;
                }
            }
            match std::fs::create_dir(dir) {
                Ok(()) => Ok(()),
                // Created meanwhile by another writer: check what is there now.
                Err(e) if e.kind() == io::ErrorKind::AlreadyExists => ensure_dir(dir),
                Err(e) => Err(e),
            }
        }
        Err(e) => Err(e),
    }
}

/// [`ensure_dir`] on every directory from just below `root` down to `dir` (which must lie
/// under `root`): the directories bilayer makes inside a directory it was given, none of
/// which may be a link. `root` itself is the user's and is not checked.
pub fn ensure_dir_within(root: &Path, dir: &Path) -> io::Result<()> {
    let rel = dir.strip_prefix(root).map_err(|_| {
        io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("is not inside {}", root.display()),
        )
    })?;
    let mut at = root.to_path_buf();
    for part in rel.components() {
        at.push(part);
        ensure_dir(&at).map_err(|e| {
            if at.as_path() == dir {
                e
            } else {
                io::Error::new(e.kind(), format!("{}: {e}", at.display()))
            }
        })?;
    }
    Ok(())
}

/// Opens `path` for writing without following a link at `path`, after checking that its
/// directory is not a link either (the directory is created if missing, as [`ensure_dir`]).
pub fn open_for_write(path: &Path, mode: WriteMode) -> io::Result<File> {
    ensure_dir(parent_of(path))?;
    let mut options = OpenOptions::new();
    match mode {
        WriteMode::Truncate => options.write(true).create(true).truncate(true),
        WriteMode::Append => options.append(true).create(true),
        WriteMode::ReadWriteKeep => options.read(true).write(true).create(true).truncate(false),
        WriteMode::CreateNew => options.write(true).create_new(true),
    };
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NOFOLLOW | libc::O_CLOEXEC);
    }
    options.open(path).map_err(|e| {
        // O_NOFOLLOW on a link fails with ELOOP; say what it means.
        if e.raw_os_error() == Some(libc::ELOOP) || is_link(path) {
            link_error()
        } else {
            e
        }
    })
}

/// Writes `contents` to `path` (created or truncated) without following a link.
pub fn write_nofollow(path: &Path, contents: &[u8]) -> io::Result<()> {
    use std::io::Write;
    let mut file = open_for_write(path, WriteMode::Truncate)?;
    file.write_all(contents)?;
    file.flush()
}

/// What kind of thing a non-regular file is, for a message.
fn kind_of(meta: &std::fs::Metadata) -> &'static str {
    let kind = meta.file_type();
    if kind.is_dir() {
        return "a directory";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt;
        if kind.is_fifo() {
            return "a FIFO";
        }
        if kind.is_char_device() || kind.is_block_device() {
            return "a device";
        }
        if kind.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// Opens `path` for reading a regular file, without blocking on a FIFO (links are followed:
/// reading through one is harmless once what it points to is checked).
fn open_regular(path: &Path) -> io::Result<(File, u64)> {
    let mut options = OpenOptions::new();
    options.read(true);
    #[cfg(unix)]
    {
        use std::os::unix::fs::OpenOptionsExt;
        options.custom_flags(libc::O_NONBLOCK | libc::O_CLOEXEC);
    }
    let file = options.open(path)?;
    let meta = file.metadata()?;
    if !meta.is_file() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "is {}, not a regular file: bilayer reads only regular files here; put the file itself in its place",
                kind_of(&meta)
            ),
        ));
    }
    Ok((file, meta.len()))
}

/// The error for a file beyond its bound.
fn too_large(size: u64, limit: u64, what: &str) -> io::Error {
    io::Error::new(
        io::ErrorKind::FileTooLarge,
        format!(
            "{size} bytes, more than the {limit} bytes {what} can be, so it was not read: check that it is the right file (a copy bilayer wrote is never so large)"
        ),
    )
}

/// Reads a regular file of at most `limit` bytes whole. `what` names it in the message of a
/// file beyond the bound ("a plan", "a chunk's summary"). Refuses, without blocking and before
/// allocating, anything that is not a regular file, and a file larger than `limit`.
pub fn read_bounded(path: &Path, limit: u64, what: &str) -> io::Result<Vec<u8>> {
    let (file, size) = open_regular(path)?;
    if size > limit {
        return Err(too_large(size, limit, what));
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit + 1).read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_large(bytes.len() as u64, limit, what));
    }
    Ok(bytes)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_text_bounded(path: &Path, limit: u64, what: &str) -> io::Result<String> {
    String::from_utf8(read_bounded(path, limit, what)?).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!("is not UTF-8 text (byte {})", e.utf8_error().valid_up_to()),
        )
    })
}

/// The last `max` bytes of a regular file (all of it if shorter) as lossy UTF-8, and the
/// file's length in bytes: what a message quotes of a log that may be any size.
pub fn read_tail(path: &Path, max: u64) -> io::Result<(String, u64)> {
    use std::io::{Seek, SeekFrom};
    let (mut file, size) = open_regular(path)?;
    let start = size.saturating_sub(max);
    file.seek(SeekFrom::Start(start))?;
    let mut bytes = Vec::with_capacity(size.min(max) as usize);
    file.take(max).read_to_end(&mut bytes)?;
    Ok((String::from_utf8_lossy(&bytes).into_owned(), size))
}

/// The lines of a file, read one at a time whatever its size: each line is cut to at most
/// `max` bytes (the rest of a longer line is skipped, not kept), its line break removed, and
/// invalid UTF-8 replaced. The iteration ends at the end of the file or at a read error. For
/// scanning what an external program printed.
pub struct BoundedLines {
    reader: io::BufReader<File>,
    max: usize,
    line: Vec<u8>,
}

/// The [`BoundedLines`] of the regular file `path`, each at most `max` bytes.
pub fn lines_bounded(path: &Path, max: usize) -> io::Result<BoundedLines> {
    let (file, _) = open_regular(path)?;
    Ok(BoundedLines {
        reader: io::BufReader::new(file),
        max: max.max(1),
        line: Vec::new(),
    })
}

impl BoundedLines {
    /// Skips what is left of the current line, up to and including its line break.
    fn skip_rest_of_line(&mut self) -> io::Result<()> {
        use std::io::BufRead;
        loop {
            let available = self.reader.fill_buf()?;
            if available.is_empty() {
                return Ok(());
            }
            match available.iter().position(|&b| b == b'\n') {
                Some(at) => {
                    self.reader.consume(at + 1);
                    return Ok(());
                }
                None => {
                    let n = available.len();
                    self.reader.consume(n);
                }
            }
        }
    }
}

impl Iterator for BoundedLines {
    type Item = String;

    fn next(&mut self) -> Option<String> {
        use std::io::BufRead;
        self.line.clear();
        let n = (&mut self.reader)
            .take(self.max as u64)
            .read_until(b'\n', &mut self.line)
            .ok()?;
        if n == 0 {
            return None;
        }
        if self.line.last() == Some(&b'\n') {
            self.line.pop();
            if self.line.last() == Some(&b'\r') {
                self.line.pop();
            }
        } else if n == self.max {
            self.skip_rest_of_line().ok()?;
        }
        Some(String::from_utf8_lossy(&self.line).into_owned())
    }
}

/// Copies the regular file `from` to `to`: whole if it holds at most `keep` bytes, else its
/// first and last `keep / 2` bytes with a line between them saying how many bytes were cut.
/// Reads and writes in small pieces, so a copy costs little memory whatever the file's size.
/// Returns the size of `from`.
pub fn copy_head_and_tail(from: &Path, to: &mut impl io::Write, keep: u64) -> io::Result<u64> {
    use std::io::{Seek, SeekFrom};
    let (mut file, size) = open_regular(from)?;
    if size <= keep {
        io::copy(&mut (&mut file).take(keep), to)?;
        return Ok(size);
    }
    let half = keep / 2;
    io::copy(&mut (&mut file).take(half), to)?;
    let cut = size - 2 * half;
    write!(
        to,
        "\n[... {cut} bytes cut: the output was {size} bytes ...]\n"
    )?;
    file.seek(SeekFrom::Start(size - half))?;
    io::copy(&mut file.take(half), to)?;
    Ok(size)
}

/// Whether `c` would act on a terminal rather than show: C0 and C1 controls (ESC, BEL, CSI,
/// OSC, DEL, ...) other than newline and tab, and the Unicode bidirectional controls that
/// reorder what is shown.
fn acts_on_terminal(c: char) -> bool {
    (c.is_control() && c != '\n' && c != '\t')
        || matches!(c, '\u{200e}' | '\u{200f}' | '\u{202a}'..='\u{202e}' | '\u{2066}'..='\u{2069}')
}

/// `text` with every character that would act on a terminal written as a visible escape
/// (`\x1b`, `\u{202e}`); newlines and tabs are kept. For everything bilayer echoes from a file
/// or an external program.
pub fn printable(text: &str) -> Cow<'_, str> {
    if !text.chars().any(acts_on_terminal) {
        return Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        if acts_on_terminal(c) {
            if (c as u32) < 0x100 {
                out.push_str(&format!("\\x{:02x}", c as u32));
            } else {
                out.push_str(&format!("\\u{{{:x}}}", c as u32));
            }
        } else {
            out.push(c);
        }
    }
    Cow::Owned(out)
}

/// [`printable`] on one line: newlines and tabs are escaped too.
pub fn printable_line(text: &str) -> String {
    printable(text).replace('\n', "\\n").replace('\t', "\\t")
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn a_link_is_refused_where_bilayer_writes_and_the_victim_is_unchanged() {
        let dir = tempfile::tempdir().unwrap();
        let victim = dir.path().join("victim");
        std::fs::write(&victim, "precious").unwrap();
        let planted = dir.path().join("out.lock");
        std::os::unix::fs::symlink(&victim, &planted).unwrap();
        for mode in [
            WriteMode::Truncate,
            WriteMode::Append,
            WriteMode::ReadWriteKeep,
            WriteMode::CreateNew,
        ] {
            let err = open_for_write(&planted, mode).unwrap_err();
            assert!(err.to_string().contains("symbolic link"), "{mode:?}: {err}");
        }
        assert_eq!(std::fs::read_to_string(&victim).unwrap(), "precious");
    }

    #[test]
    fn a_linked_directory_is_refused_below_the_directory_given() {
        let dir = tempfile::tempdir().unwrap();
        let elsewhere = dir.path().join("elsewhere");
        std::fs::create_dir(&elsewhere).unwrap();
        let plan = dir.path().join("plan");
        std::fs::create_dir(&plan).unwrap();
        std::os::unix::fs::symlink(&elsewhere, plan.join("chunks")).unwrap();
        assert!(ensure_dir(&plan.join("chunks")).is_err());
        assert!(open_for_write(&plan.join("chunks/x.json"), WriteMode::Truncate).is_err());
        assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
        let err = ensure_dir_within(dir.path(), &plan.join("chunks/chunk-3")).unwrap_err();
        assert!(
            err.to_string().contains("chunks: is a symbolic link"),
            "{err}"
        );
        assert_eq!(std::fs::read_dir(&elsewhere).unwrap().count(), 0);
        ensure_dir(&plan.join("new/deeper")).unwrap();
        assert!(plan.join("new/deeper").is_dir());
    }

    #[test]
    fn reads_refuse_devices_fifos_and_files_beyond_their_bound_without_blocking() {
        let dir = tempfile::tempdir().unwrap();
        let zero = dir.path().join("plan.json");
        std::os::unix::fs::symlink("/dev/zero", &zero).unwrap();
        let err = read_bounded(&zero, 1 << 20, "a plan").unwrap_err();
        assert!(err.to_string().contains("a device"), "{err}");
        let fifo = dir.path().join("result.json");
        let c = std::ffi::CString::new(fifo.to_str().unwrap()).unwrap();
        assert_eq!(unsafe { libc::mkfifo(c.as_ptr(), 0o600) }, 0);
        let err = read_bounded(&fifo, 1 << 20, "a result").unwrap_err();
        assert!(err.to_string().contains("a FIFO"), "{err}");
        let big = dir.path().join("big");
        std::fs::write(&big, vec![b'x'; 2000]).unwrap();
        let err = read_bounded(&big, 1000, "a summary").unwrap_err();
        assert!(
            err.to_string()
                .contains("more than the 1000 bytes a summary"),
            "{err}"
        );
        assert_eq!(read_bounded(&big, 2000, "a summary").unwrap().len(), 2000);
        let (tail, size) = read_tail(&big, 10).unwrap();
        assert_eq!((tail.len(), size), (10, 2000));
    }

    #[test]
    fn long_lines_are_cut_and_big_files_copied_as_head_and_tail() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out");
        let long = "y".repeat(100);
        std::fs::write(&path, format!("ab\r\n{long}\ncd\n\nlast")).unwrap();
        let lines: Vec<String> = lines_bounded(&path, 10).unwrap().collect();
        assert_eq!(lines, ["ab", "yyyyyyyyyy", "cd", "", "last"]);
        let mut copy = Vec::new();
        assert_eq!(copy_head_and_tail(&path, &mut copy, 8).unwrap(), 113);
        let copy = String::from_utf8(copy).unwrap();
        assert_eq!(
            copy,
            "ab\r\n\n[... 105 bytes cut: the output was 113 bytes ...]\nlast"
        );
        let mut whole = Vec::new();
        copy_head_and_tail(&path, &mut whole, 1000).unwrap();
        assert_eq!(whole, std::fs::read(&path).unwrap());
    }

    #[test]
    fn terminal_controls_are_made_visible() {
        assert_eq!(printable("plain\ttext\n"), "plain\ttext\n");
        assert_eq!(
            printable("\u{1b}]0;owned\u{7}red\u{1b}[31m\u{9b}x\u{202e}"),
            "\\x1b]0;owned\\x07red\\x1b[31m\\x9bx\\u{202e}"
        );
        assert_eq!(printable_line("a\nb"), "a\\nb");
    }

    proptest! {
        #[test]
        fn printable_text_has_no_character_that_acts_on_a_terminal(s in any::<String>()) {
            let shown = printable(&s);
            prop_assert!(!shown.chars().any(acts_on_terminal));
            if !s.chars().any(acts_on_terminal) {
                prop_assert_eq!(shown.as_ref(), s.as_str());
            }
        }
    }
}
