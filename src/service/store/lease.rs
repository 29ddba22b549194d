//! Lease arithmetic, the same in both back-ends. Whose clock a lease runs on is the
//! back-end's: SQLite's is this process's (`store::now_ms`), PostgreSQL's the
//! database's (`now_ms()` in its migration), so that many machines agree.

use std::time::Duration;

/// A lease as stored: whole milliseconds. A lease too long for that is a quarter of
/// the range, so that adding it to a time cannot overflow.
pub fn lease_ms(lease: Duration) -> i64 {
    i64::try_from(lease.as_millis()).unwrap_or(i64::MAX / 2)
}

/// When a lease taken at `now_ms` for `lease` runs out [Unix ms].
pub fn lease_until(now_ms: i64, lease: Duration) -> i64 {
    now_ms.saturating_add(lease_ms(lease))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn leases_are_whole_milliseconds_and_never_overflow() {
        assert_eq!(lease_ms(Duration::from_micros(1_500_999)), 1500);
        assert_eq!(lease_until(1000, Duration::from_secs(30)), 31_000);
        assert_eq!(lease_ms(Duration::MAX), i64::MAX / 2);
        assert_eq!(lease_until(i64::MAX / 2 + 10, Duration::MAX), i64::MAX);
    }
}
