//! The store: ships, scenarios, the job queue, results and sweeps, behind one small
//! trait (`Store`) so that both back-ends pass the same tests (`tests/store_contract.rs`).
//! `model.rs` holds the trait and the records it speaks in; this file re-exports them and
//! holds `open`, which picks the back-end from a database URL (the back-ends import
//! `model.rs`, never this file); `sqlite.rs` is the embedded default, `postgres.rs` the
//! shared one for many worker machines. What both back-ends do alike is written once
//! here: `rows.rs` (rows to records), `shared.rs` (the statements with no dialect in
//! them: reads, ships, motion records, the history's parameters), `lease.rs`.
//!
//! Leases: `claim` gives the job to one worker until its lease ends; `heartbeat` renews
//! it. A job whose lease ran out (its worker died) is claimable again. Every write of a
//! running job names its attempt (`Claimed::attempt`, the job's `attempts` counter when
//! claimed) and only applies while the job is still running under that attempt, so a
//! worker that lost its lease can never overwrite the new attempt's work, and a result is
//! written once (plus the `results` primary key).
//!
//! Parts: a sweep question's job splits its runs into part jobs (`enqueue_parts`), each
//! claimed, leased and written like any job. Meanwhile the question's job is *parked*:
//! `running` without a lease, so no claim takes it and its old attempt can no longer
//! write. The transaction that ends the last open part (done, failed, cancelled) puts
//! the question back in the queue, so exactly one worker joins the round, and a join
//! lost with its worker is claimed again like any job: the join is driven by the
//! database, never by a process's memory.

use std::path::Path;
use std::sync::Arc;

use super::postgres::PgStore;
use super::sqlite::SqliteStore;

pub mod lease;
pub mod model;
pub mod rows;
pub mod shared;

pub use model::*;

/// Why `open` failed.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    #[error(
        "{url}: unsupported database scheme {scheme:?}; give postgres://…, \
         sqlite://FILE, sqlite::memory: or a file path"
    )]
    Scheme { url: String, scheme: String },
    #[error("{url}: no database file in the URL")]
    NoFile { url: String },
    #[error("{url}: {source}")]
    Db {
        url: String,
        #[source]
        source: sqlx::Error,
    },
}

/// Where a database URL points.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location<'a> {
    SqliteFile(&'a Path),
    SqliteMemory,
    /// A `postgres://` or `postgresql://` URL, as libpq reads it.
    Postgres(&'a str),
}

impl<'a> Location<'a> {
    /// Read a database URL: `sqlite://FILE` (as sqlx: `sqlite:///abs` is absolute),
    /// `sqlite:FILE`, `sqlite::memory:`, or a bare file path (no scheme). A scheme is
    /// two or more letters, digits, `+`, `-`, `.` before the first `:`, so `C:\x.db`
    /// and `/a:b.db` stay paths.
    pub fn parse(url: &'a str) -> Result<Location<'a>, OpenError> {
        let scheme = url.split_once(':').filter(|(s, _)| {
            s.len() > 1
                && s.starts_with(|c: char| c.is_ascii_alphabetic())
                && s.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "+-.".contains(c))
        });
        let Some((scheme, rest)) = scheme else {
            return Ok(Location::SqliteFile(Path::new(url)));
        };
        if scheme.eq_ignore_ascii_case("postgres") || scheme.eq_ignore_ascii_case("postgresql") {
            return Ok(Location::Postgres(url));
        }
        if !scheme.eq_ignore_ascii_case("sqlite") {
            return Err(OpenError::Scheme {
                url: url.to_string(),
                scheme: scheme.to_string(),
            });
        }
        let rest = rest.strip_prefix("//").unwrap_or(rest);
        match rest {
            ":memory:" => Ok(Location::SqliteMemory),
            "" => Err(OpenError::NoFile {
                url: url.to_string(),
            }),
            path => Ok(Location::SqliteFile(Path::new(path))),
        }
    }
}

/// Open (creating if needed) the store a database URL names and apply its migrations.
/// The one place that knows the back-ends: a new one is a new arm here.
pub async fn open(url: &str) -> Result<Arc<dyn Store>, OpenError> {
    let db = |source| OpenError::Db {
        url: url.to_string(),
        source,
    };
    Ok(match Location::parse(url)? {
        Location::SqliteFile(path) => Arc::new(SqliteStore::open(path).await.map_err(db)?),
        Location::SqliteMemory => Arc::new(SqliteStore::open_in_memory().await.map_err(db)?),
        Location::Postgres(url) => Arc::new(PgStore::open(url).await.map_err(db)?),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls_and_bare_paths_pick_sqlite() {
        let file = |s| Some(Location::SqliteFile(Path::new(s)));
        let parse = |url| Location::parse(url).ok();
        assert_eq!(parse("shipevac.db"), file("shipevac.db"));
        assert_eq!(parse("/data/x.db"), file("/data/x.db"));
        assert_eq!(parse("/data/a:b.db"), file("/data/a:b.db"));
        assert_eq!(parse("C:\\data\\x.db"), file("C:\\data\\x.db"));
        assert_eq!(parse("sqlite://x.db"), file("x.db"));
        assert_eq!(parse("sqlite:///data/x.db"), file("/data/x.db"));
        assert_eq!(parse("sqlite:x.db"), file("x.db"));
        assert_eq!(parse("sqlite::memory:"), Some(Location::SqliteMemory));
        assert_eq!(parse("sqlite://:memory:"), Some(Location::SqliteMemory));
    }

    #[test]
    fn another_scheme_is_an_error_naming_it() {
        let e = Location::parse("mysql://u@host/db").unwrap_err();
        assert!(matches!(&e, OpenError::Scheme { scheme, .. } if scheme == "mysql"));
        assert!(e.to_string().contains("\"mysql\""), "{e}");
        assert_eq!(
            Location::parse("postgres://u@host/db").ok(),
            Some(Location::Postgres("postgres://u@host/db"))
        );
        assert!(matches!(
            Location::parse("sqlite://"),
            Err(OpenError::NoFile { .. })
        ));
    }

    #[tokio::test]
    async fn memory_and_file_stores_open_and_answer() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("t.db");
        for url in [
            "sqlite::memory:".to_string(),
            path.display().to_string(),
            format!("sqlite://{}", path.display()),
        ] {
            let store = open(&url).await.unwrap();
            store.ping().await.unwrap();
            assert_eq!(store.recover().await.unwrap(), 0, "{url}");
        }
    }
}
