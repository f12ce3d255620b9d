//! What the program reads from names a user gives it: files (scenes, URDFs, conditions,
//! scripts, logs) and names that become file names (scenes, conditions).
//!
//! Hazard: `std::fs::read` on a FIFO blocks forever and on `/dev/zero` grows without bound.
//! Every user-named file goes through [`read_text`] or [`read_bytes`], which refuse what is not
//! a regular file and cap the size before reading.

use std::io::{self, Read};
use std::path::Path;

/// The largest input file read (a scene, URDF, condition, script or log): far above any real
/// one (the default scene's logs are about 5 MB), far below what would exhaust memory.
pub const MAX_INPUT_BYTES: u64 = 256 << 20;

/// Reads a regular file of at most `limit` bytes. A folder, device, FIFO or socket is
/// refused without being opened (opening a FIFO would wait for a writer).
pub fn read_bytes(path: &Path, limit: u64) -> io::Result<Vec<u8>> {
    let meta = std::fs::metadata(path)?;
    if !meta.is_file() {
        let what = if meta.is_dir() {
            "a folder"
        } else {
            "a device, pipe or socket"
        };
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!("it is {what}, not a regular file"),
        ));
    }
    let too_big = || {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "it is larger than the {} MiB this program reads",
                limit >> 20
            ),
        )
    };
    if meta.len() > limit {
        return Err(too_big());
    }
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    // The file may grow while it is read: never take more than the limit.
    std::fs::File::open(path)?
        .take(limit + 1)
        .read_to_end(&mut bytes)?;
    if bytes.len() as u64 > limit {
        return Err(too_big());
    }
    Ok(bytes)
}

/// [`read_bytes`] as UTF-8 text.
pub fn read_text(path: &Path, limit: u64) -> io::Result<String> {
    String::from_utf8(read_bytes(path, limit)?).map_err(|e| {
        io::Error::new(
            io::ErrorKind::InvalidData,
            format!(
                "it is not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            ),
        )
    })
}

/// Longest name that becomes a file name.
pub const MAX_NAME_CHARS: usize = 64;

/// Checks a name that becomes a file or folder name (`<condition>.mp4`, `videos/<scene>/`):
/// 1–64 of `A–Z a–z 0–9 _ - .`, not starting with a dot. Regression (issue 14): a condition
/// named `"../x"` or a scene named `"/tmp/x"` wrote outside the output folder. Returns what is
/// wrong with it.
pub fn check_plain_name(name: &str) -> Result<(), String> {
    if name.is_empty() {
        return Err("the name is empty".into());
    }
    if name.chars().count() > MAX_NAME_CHARS {
        return Err(format!(
            "the name is longer than {MAX_NAME_CHARS} characters"
        ));
    }
    if let Some(c) = name
        .chars()
        .find(|c| !(c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.')))
    {
        return Err(format!(
            "the name \"{}\" contains {c:?}, which a file name may not",
            name.escape_debug()
        ));
    }
    if name.starts_with('.') {
        return Err(format!("the name \"{name}\" starts with a dot"));
    }
    Ok(())
}

/// Longest spoken line (a bubble of about five lines, a subtitle of three).
pub const MAX_SPOKEN_CHARS: usize = 200;

/// Checks text that will be spoken, shown in a bubble and written to the subtitle track
/// (a script's `say`, a kind's spoken name). Only text that reaches all three literally is
/// accepted. Regression (issue 14): a `\r` forged a subtitle cue of its own, `{\an8}`, `\N`
/// and `<b>` were read as subtitle formatting, and an empty line panicked the renderer.
/// Returns what is wrong with it.
pub fn check_spoken_text(text: &str) -> Result<(), String> {
    if text.trim().is_empty() {
        return Err("the line is empty".into());
    }
    if text.chars().count() > MAX_SPOKEN_CHARS {
        return Err(format!(
            "the line is longer than {MAX_SPOKEN_CHARS} characters"
        ));
    }
    if let Some(c) = text
        .chars()
        .find(|c| c.is_control() || matches!(c, '{' | '}' | '\\' | '<' | '>'))
    {
        return Err(format!(
            "the line \"{}\" contains {c:?}, which subtitles would not show as written",
            text.escape_debug()
        ));
    }
    Ok(())
}

/// The hint that goes with [`check_spoken_text`]'s errors.
pub const SPOKEN_TEXT_HINT: &str = "write plain words and punctuation, at most 200 characters, without line breaks, tabs, braces, backslashes or angle brackets";

/// The hint that goes with [`check_plain_name`]'s errors.
pub const PLAIN_NAME_HINT: &str =
    "use letters, digits, '_', '-' and '.' only (it becomes a file name), e.g. \"condition_2\"";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_that_would_leave_the_output_folder_are_refused() {
        for bad in [
            "", "../x", "/tmp/x", "a/b", "a\\b", ".hidden", "..", "a b", "a\nb", "é",
        ] {
            assert!(check_plain_name(bad).is_err(), "{bad:?} was accepted");
        }
        assert!(check_plain_name(&"x".repeat(65)).is_err());
        for good in ["condition_2", "toolkit", "pilot-2", "v1.2", &"x".repeat(64)] {
            assert_eq!(check_plain_name(good), Ok(()), "{good:?}");
        }
    }

    #[test]
    fn spoken_text_that_subtitles_would_reinterpret_is_refused() {
        for bad in [
            "",
            "  ",
            "a\rb",
            "a\nb",
            "\t",
            "{\\an8}x",
            "a\\Nb",
            "<b>x</b>",
            &"x".repeat(201),
        ] {
            assert!(check_spoken_text(bad).is_err(), "{bad:?} was accepted");
        }
        for good in [
            "Here, take this screwdriver.",
            "hex key",
            "Is it 3 or 4? Yes: 50% & more!",
            "Größe",
        ] {
            assert_eq!(check_spoken_text(good), Ok(()), "{good:?}");
        }
    }

    #[test]
    fn devices_folders_and_oversized_files_are_refused_without_reading_them() {
        let dir = std::env::temp_dir().join(format!("virtuesim-input-{}", std::process::id()));
        std::fs::create_dir_all(&dir).expect("temp dir");
        let e = read_bytes(&dir, MAX_INPUT_BYTES).expect_err("a folder");
        assert!(e.to_string().contains("a folder"), "{e}");
        let e = read_bytes(Path::new("/dev/zero"), MAX_INPUT_BYTES).expect_err("a device");
        assert!(e.to_string().contains("not a regular file"), "{e}");
        let big = dir.join("big.txt");
        std::fs::write(&big, vec![b'a'; 2048]).expect("write");
        let e = read_bytes(&big, 1024).expect_err("too big");
        assert!(e.to_string().contains("larger than"), "{e}");
        assert_eq!(read_text(&big, 4096).expect("small enough").len(), 2048);
        std::fs::write(&big, [0xff, 0xfe]).expect("write");
        assert!(read_text(&big, 4096).is_err(), "not UTF-8");
        let _ = std::fs::remove_dir_all(&dir);
    }
}
