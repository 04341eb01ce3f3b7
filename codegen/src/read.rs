//! Reading input files within a size limit: the limit is enforced while reading (a capped
//! reader), so `/dev/zero` or an endless pipe costs at most the limit, never all memory.

use std::io::Read as _;
use std::path::Path;

/// The text of `path`, refused past `max_bytes` (read at most one byte beyond it) or when it is
/// not UTF-8. The error does not name the path: callers put it in front.
pub fn read_to_string_capped(path: &Path, max_bytes: u64, what: &str) -> Result<String, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read {what}: {e}"))?;
    let mut bytes = Vec::new();
    file.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read {what}: {e}"))?;
    if bytes.len() as u64 > max_bytes {
        return Err(format!(
            "{what} larger than {max_bytes} bytes ({}), the limit",
            human_bytes(max_bytes)
        ));
    }
    String::from_utf8(bytes).map_err(|e| {
        format!(
            "{what} is not UTF-8 text (invalid byte at offset {})",
            e.utf8_error().valid_up_to()
        )
    })
}

/// At most the first `max_bytes` bytes of `path`.
pub fn read_prefix(path: &Path, max_bytes: u64) -> Result<Vec<u8>, String> {
    let file = std::fs::File::open(path).map_err(|e| format!("cannot read: {e}"))?;
    let mut bytes = Vec::new();
    file.take(max_bytes)
        .read_to_end(&mut bytes)
        .map_err(|e| format!("cannot read: {e}"))?;
    Ok(bytes)
}

/// `64 MiB`, `1 MiB`, `512 KiB`: how the limits are documented.
fn human_bytes(n: u64) -> String {
    if n >= 1 << 20 && n.is_multiple_of(1 << 20) {
        format!("{} MiB", n >> 20)
    } else if n >= 1 << 10 && n.is_multiple_of(1 << 10) {
        format!("{} KiB", n >> 10)
    } else {
        format!("{n} bytes")
    }
}
