//! Descriptions of segments read from a file, for matching against instructions.

use std::path::Path;

/// A descriptions file that cannot be used: the file and the problem.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DescriptionsError(pub String);

fn invalid(message: String) -> DescriptionsError {
    DescriptionsError(message)
}

/// Reads a descriptions file: a JSON array of strings, `{"descriptions": [...]}`, or what
/// `lfo describe --json` writes (objects with each segment's `text`, in segment order).
pub fn read_descriptions(path: &Path) -> Result<Vec<String>, DescriptionsError> {
    let bytes = std::fs::read(path).map_err(|e| invalid(format!("{}: {e}", path.display())))?;
    let text = std::str::from_utf8(&bytes).map_err(|e| {
        invalid(format!(
            "{}: not valid UTF-8 (invalid byte at offset {})",
            path.display(),
            e.valid_up_to()
        ))
    })?;
    if text.trim().is_empty() {
        return Err(invalid(format!("{}: the file is empty", path.display())));
    }
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| invalid(format!("{}: not valid JSON: {e}", path.display())))?;
    let items = match &value {
        serde_json::Value::Array(items) => items,
        serde_json::Value::Object(o) => match o.get("descriptions") {
            Some(serde_json::Value::Array(items)) => items,
            Some(_) => {
                return Err(invalid(format!(
                    "{}: \"descriptions\" must be an array of strings",
                    path.display()
                )))
            }
            None => {
                return Err(invalid(format!(
                    "{}: expected a JSON array of strings or {{\"descriptions\": [...]}} (the object has no \"descriptions\")",
                    path.display()
                )))
            }
        },
        _ => {
            return Err(invalid(format!(
                "{}: expected a JSON array of strings or {{\"descriptions\": [...]}}",
                path.display()
            )))
        }
    };
    let mut list = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        // A string, or an object with its "text" (as `lfo describe --json` writes them, each
        // with its segment's index, which must follow the order).
        let text = item
            .as_str()
            .or_else(|| item.get("text").and_then(|t| t.as_str()));
        let Some(text) = text else {
            return Err(invalid(format!(
                "{}: description {} is neither a string nor an object with a \"text\" string ({item})",
                path.display(),
                i + 1
            )));
        };
        if let Some(segment) = item.get("segment") {
            if segment.as_u64() != Some(i as u64) {
                return Err(invalid(format!(
                    "{}: description {} is for segment {segment}, not segment {i}",
                    path.display(),
                    i + 1
                )));
            }
        }
        list.push(text.to_owned());
    }
    if list.is_empty() {
        return Err(invalid(format!("{}: no descriptions", path.display())));
    }
    if let Some(i) = list.iter().position(|s| s.trim().is_empty()) {
        return Err(invalid(format!(
            "{}: description {} is empty (write \"nothing\" for unintended motion)",
            path.display(),
            i + 1
        )));
    }
    Ok(list)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::path::PathBuf;

    fn write(bytes: &[u8]) -> (tempfile::TempDir, PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("descriptions.json");
        std::fs::write(&p, bytes).unwrap();
        (dir, p)
    }

    fn err(bytes: &[u8]) -> String {
        let (_d, p) = write(bytes);
        let e = read_descriptions(&p).unwrap_err();
        assert!(e.0.starts_with(&p.display().to_string()), "{}", e.0);
        e.0
    }

    #[test]
    fn both_layouts_are_read() {
        let (_d, p) = write(br#"["open the door", "nothing"]"#);
        assert_eq!(read_descriptions(&p).unwrap(), ["open the door", "nothing"]);
        let (_d, p) = write(br#"{"descriptions": ["take the cup"], "model": "kinematic"}"#);
        assert_eq!(read_descriptions(&p).unwrap(), ["take the cup"]);
        // What `lfo describe --json` writes.
        let (_d, p) = write(
            br#"[{"segment": 0, "text": "nothing"}, {"segment": 1, "text": "open the door", "event": {"kind": "turn"}}]"#,
        );
        assert_eq!(read_descriptions(&p).unwrap(), ["nothing", "open the door"]);
    }

    #[test]
    fn bad_files_are_clear_errors() {
        assert!(err(b"").ends_with("the file is empty"));
        assert!(err(b"[\"a\", \xff]").contains("not valid UTF-8 (invalid byte at offset 6)"));
        assert!(err(b"[\"a\",").contains("not valid JSON"));
        assert!(err(b"[]").ends_with("no descriptions"));
        assert!(err(br#"["a", "  "]"#).contains("description 2 is empty"));
        assert!(err(br#"["a", 3]"#).contains("description 2 is neither a string nor an object"));
        assert!(err(br#"[{"segment": 1, "text": "a"}]"#)
            .contains("description 1 is for segment 1, not segment 0"));
        assert!(err(br#"{"captions": []}"#).contains("has no \"descriptions\""));
        assert!(err(br#"{"descriptions": "a"}"#).contains("must be an array of strings"));
        assert!(err(br#""a""#).contains("expected a JSON array"));
    }
}
