//! The exit status of every `coopnav-zenoh` command, in one place.
//!
//! | code | meaning | who |
//! |---:|---|---|
//! | 0 | the run ended as planned and every check held | every command |
//! | 1 | anything else that went wrong: a transport, file or protocol failure | every command |
//! | 2 | an invalid option or configuration (named in the message), a certificate of another member | every command, at start |
//! | 3 | containment failed: some set lost the truth | `world`, `launch` |
//! | 4 | a vehicle was lost and had not come back when the run ended | `world`, `launch` |
//! | 5 | a named timeout elapsed (`--join-timeout`, `--idle-timeout`, …) | every command |
//! | 6 | the world refused this vehicle (another configuration, or it cannot rejoin) | `vehicle` |
//! | 128 + s | stopped by signal `s` (130: SIGINT, 143: SIGTERM), after a clean shutdown | `world`, `vehicle`, `launch` |
//!
//! When several apply, the world reports the first of containment (3) and a
//! lost vehicle (4); a signal (128 + s) wins over both, since the run did
//! not end. A vehicle that never started (`launch --skip`, or one refused
//! before slot 1) is not a failure of the run: the summary lists it.

use std::process::ExitCode;

use crate::error::Error;

/// What a command's exit status says.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Exit {
    /// 0.
    Success,
    /// 1.
    Failure,
    /// 2.
    Invalid,
    /// 3.
    Containment,
    /// 4.
    Lost,
    /// 5.
    Timeout,
    /// 6.
    Refused,
    /// 128 + the signal number.
    Signal(i32),
}

impl Exit {
    /// The numeric status.
    pub fn code(self) -> u8 {
        match self {
            Exit::Success => 0,
            Exit::Failure => 1,
            Exit::Invalid => 2,
            Exit::Containment => 3,
            Exit::Lost => 4,
            Exit::Timeout => 5,
            Exit::Refused => 6,
            Exit::Signal(s) => u8::try_from(128 + s.clamp(1, 127)).unwrap_or(u8::MAX),
        }
    }

    /// The status of a child process that exited with `code` (`None`:
    /// killed by a signal, which is a failure of that child).
    pub fn of_code(code: Option<i32>) -> Exit {
        match code {
            Some(0) => Exit::Success,
            Some(2) => Exit::Invalid,
            Some(3) => Exit::Containment,
            Some(4) => Exit::Lost,
            Some(5) => Exit::Timeout,
            Some(6) => Exit::Refused,
            Some(c) if (129..=255).contains(&c) => Exit::Signal(c - 128),
            _ => Exit::Failure,
        }
    }

    /// The status that reports `e`.
    pub fn of_error(e: &Error) -> Exit {
        match e {
            Error::Args(_) | Error::Tls(_) => Exit::Invalid,
            Error::Timeout(_) => Exit::Timeout,
            Error::Refused(_) => Exit::Refused,
            Error::Stopped(s) => Exit::Signal(*s),
            _ => Exit::Failure,
        }
    }
}

impl From<Exit> for ExitCode {
    fn from(e: Exit) -> ExitCode {
        ExitCode::from(e.code())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_are_distinct_and_read_back() {
        let all = [
            Exit::Success,
            Exit::Failure,
            Exit::Invalid,
            Exit::Containment,
            Exit::Lost,
            Exit::Timeout,
            Exit::Refused,
            Exit::Signal(2),
            Exit::Signal(15),
        ];
        for (i, a) in all.iter().enumerate() {
            assert_eq!(Exit::of_code(Some(i32::from(a.code()))), *a);
            for b in &all[i + 1..] {
                assert_ne!(a.code(), b.code());
            }
        }
        assert_eq!(Exit::Signal(15).code(), 143);
        assert_eq!(Exit::of_code(None), Exit::Failure);
        assert_eq!(Exit::of_error(&Error::Args("x".into())), Exit::Invalid);
    }
}
