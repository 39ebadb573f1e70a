//! `fmuResourceLocation`: a `file` URI (RFC 8089) to a local path.
//!
//! Accepted: `file:///abs/path`, `file://localhost/abs/path`, `file:/abs/path`, with
//! percent-encoded bytes (`%20` for a space, `%25` for `%`, UTF-8 sequences such as `%C3%A9`)
//! decoded; also a bare absolute path (`/abs/path`, taken literally, as some importers
//! pass). Refused: other schemes, other hosts, relative paths, malformed escapes, `%00`.

use std::ffi::OsString;
use std::fmt;
use std::os::unix::ffi::OsStringExt;
use std::path::PathBuf;

/// Why a resource location names no local directory; each variant keeps the location as
/// given.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum UriError {
    /// No `scheme:` and not an absolute path.
    NotAUri {
        /// The location as given.
        location: String,
    },
    /// A scheme other than `file`.
    Scheme {
        /// The location as given.
        location: String,
        /// Its scheme, without the colon.
        scheme: String,
    },
    /// A `file://host/…` URI naming another host.
    RemoteHost {
        /// The location as given.
        location: String,
        /// The host named.
        host: String,
    },
    /// The path after the scheme (and authority) does not start with `/`.
    RelativePath {
        /// The location as given.
        location: String,
    },
    /// A `%` not followed by two hexadecimal digits (RFC 3986 §2.1).
    MalformedEscape {
        /// The location as given.
        location: String,
        /// Byte offset of the `%` in the path.
        offset: usize,
        /// The escape as written (the `%` and up to two bytes after it).
        escape: String,
    },
    /// The path contains `%00`.
    NulByte {
        /// The location as given.
        location: String,
    },
}

impl fmt::Display for UriError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            UriError::NotAUri { location } => {
                write!(f, "`{location}` is neither a file URI nor an absolute path")
            }
            UriError::Scheme { location, scheme } => write!(
                f,
                "`{location}`: only file URIs are supported, not `{scheme}:`"
            ),
            UriError::RemoteHost { location, host } => write!(
                f,
                "`{location}`: the resources are on host `{host}`, not on this machine"
            ),
            UriError::RelativePath { location } => {
                write!(f, "`{location}`: the path is not absolute")
            }
            UriError::MalformedEscape {
                location,
                offset,
                escape,
            } => write!(
                f,
                "`{location}`: malformed percent escape `{escape}` at byte {offset}: `%` must be \
                 followed by two hexadecimal digits (RFC 3986 §2.1)"
            ),
            UriError::NulByte { location } => write!(f, "`{location}`: the path contains %00"),
        }
    }
}

impl std::error::Error for UriError {}

/// The local directory a resource location names.
pub fn resource_path(location: &str) -> Result<PathBuf, UriError> {
    if location.starts_with('/') {
        return Ok(PathBuf::from(location));
    }
    let owned = || location.to_string();
    let scheme_end = location
        .find(':')
        .ok_or_else(|| UriError::NotAUri { location: owned() })?;
    if !location[..scheme_end].eq_ignore_ascii_case("file") {
        return Err(UriError::Scheme {
            location: owned(),
            scheme: location[..scheme_end].to_string(),
        });
    }
    let rest = &location[scheme_end + 1..];
    let path = if let Some(after) = rest.strip_prefix("//") {
        let slash = after.find('/').unwrap_or(after.len());
        let host = &after[..slash];
        if !(host.is_empty() || host.eq_ignore_ascii_case("localhost")) {
            return Err(UriError::RemoteHost {
                location: owned(),
                host: host.to_string(),
            });
        }
        &after[slash..]
    } else {
        rest
    };
    if !path.starts_with('/') {
        return Err(UriError::RelativePath { location: owned() });
    }
    let bytes = percent_decode(path).map_err(|e| match e {
        Decode::Malformed { offset, escape } => UriError::MalformedEscape {
            location: owned(),
            offset,
            escape,
        },
        Decode::Nul => UriError::NulByte { location: owned() },
    })?;
    Ok(PathBuf::from(OsString::from_vec(bytes)))
}

/// Why [`percent_decode`] refused a path.
enum Decode {
    /// A `%` at byte `offset` not followed by two hexadecimal digits.
    Malformed { offset: usize, escape: String },
    /// `%00`.
    Nul,
}

/// Decodes `%XX` escapes (RFC 3986 §2.1: `%` followed by exactly two hexadecimal digits).
/// Anything else after a `%` (a sign as in `%+7`, a non-hex digit as in `%G1`, a truncated
/// `%4`) is refused, naming the byte offset and the escape.
fn percent_decode(s: &str) -> Result<Vec<u8>, Decode> {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'%' {
            let byte = hex_pair(b.get(i + 1..i + 3)).ok_or_else(|| {
                let end = (i + 3).min(b.len());
                Decode::Malformed {
                    offset: i,
                    escape: String::from_utf8_lossy(&b[i..end]).into_owned(),
                }
            })?;
            if byte == 0 {
                return Err(Decode::Nul);
            }
            out.push(byte);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    Ok(out)
}

/// The byte of two hexadecimal digits; `None` unless both are `0-9`, `a-f` or `A-F`
/// (`u8::from_str_radix` alone would accept a sign, `+7`).
fn hex_pair(pair: Option<&[u8]>) -> Option<u8> {
    let digit = |c: u8| (c as char).to_digit(16);
    match pair? {
        [hi, lo] => Some((digit(*hi)? * 16 + digit(*lo)?) as u8),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn forms() {
        let p = |s: &str| resource_path(s).map(|p| p.to_string_lossy().into_owned());
        assert_eq!(p("file:///tmp/a/resources").unwrap(), "/tmp/a/resources");
        assert_eq!(p("file:/tmp/a/resources/").unwrap(), "/tmp/a/resources/");
        assert_eq!(p("file://localhost/tmp/x").unwrap(), "/tmp/x");
        assert_eq!(p("FILE://LocalHost/tmp/x").unwrap(), "/tmp/x");
        assert_eq!(
            p("file:///tmp/with%20space/100%25").unwrap(),
            "/tmp/with space/100%"
        );
        assert_eq!(p("file:///tmp/caf%C3%A9").unwrap(), "/tmp/café");
        assert_eq!(p("file:///tmp/café").unwrap(), "/tmp/café");
        assert_eq!(p("/plain/50%/x").unwrap(), "/plain/50%/x");
        assert!(p("file://server/share").is_err());
        assert!(p("http://x/y").is_err());
        assert!(p("file:relative/path").is_err());
        assert!(p("file:///bad%2").is_err());
        assert!(p("file:///bad%zz").is_err());
        assert!(p("file:///nul%00").is_err());
        assert!(p("resources").is_err());
    }

    #[test]
    fn malformed_escapes_are_refused_with_the_escape_named() {
        for (uri, escape) in [
            ("file:///tmp/a%+7b", "`%+7`"),
            ("file:///tmp/a%-1b", "`%-1`"),
            ("file:///tmp/a%G1", "`%G1`"),
            ("file:///tmp/a%1G", "`%1G`"),
            ("file:///tmp/a%4", "`%4`"),
            ("file:///tmp/a%", "`%`"),
            ("file:///tmp/a% 1", "`% 1`"),
            ("file:///tmp/%C3%A", "`%A`"),
        ] {
            let e = resource_path(uri).expect_err(uri).to_string();
            assert!(
                e.contains("malformed percent escape") && e.contains(escape),
                "{uri}: {e}"
            );
        }
        // the typed error keeps the location and the offset of the `%` in the path
        assert_eq!(
            resource_path("file:///tmp/a%G1"),
            Err(UriError::MalformedEscape {
                location: "file:///tmp/a%G1".into(),
                offset: 6,
                escape: "%G1".into(),
            })
        );
        assert_eq!(
            resource_path("file://server/share")
                .expect_err("remote")
                .to_string(),
            "`file://server/share`: the resources are on host `server`, not on this machine"
        );
        assert_eq!(
            resource_path("file:///tmp/%7e%7E")
                .unwrap()
                .to_string_lossy(),
            "/tmp/~~"
        );
    }
}
