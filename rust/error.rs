//! Errors of the core. Every error names the quantity, the joint or index, and the value, both
//! in its message (for a user reading it at the Python prompt) and as fields (for code that
//! handles it: the binding turns them into attributes of the Python exception).

use std::fmt;

use thiserror::Error;

/// Where in an input a bad value sits, 0-based as in numpy.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Index {
    /// A scalar setting.
    None,
    /// Entry i of a 1-D array that is not per joint (intervals, times).
    Entry(usize),
    /// The entry of joint j in a per-joint array (limits).
    Joint(usize),
    /// Via-point k of joint j.
    PointJoint { point: usize, joint: usize },
}

impl Index {
    /// The joint the index names, if any.
    pub fn joint(self) -> Option<usize> {
        match self {
            Index::Joint(j) | Index::PointJoint { joint: j, .. } => Some(j),
            Index::None | Index::Entry(_) => None,
        }
    }
}

impl fmt::Display for Index {
    /// `[joint 2]`, `[3]`, `[point 1, joint 0]`, or nothing for a scalar.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Index::None => Ok(()),
            Index::Entry(i) => write!(f, "[{i}]"),
            Index::Joint(j) => write!(f, "[joint {j}]"),
            Index::PointJoint { point, joint } => write!(f, "[point {point}, joint {joint}]"),
        }
    }
}

/// What kind of mistake an error reports; the binding maps each to one Python exception class.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ErrorKind {
    /// An argument that is wrong whatever the rest of the problem (NaN, a negative limit, a
    /// wrong length, an unknown name, a setting out of its range).
    InvalidArgument,
    /// Valid arguments that together admit no motion (no joint moves, a via-point outside
    /// the position limits).
    Infeasible,
    /// The arithmetic of these values leaves the range of f64.
    NumericalRange,
}

#[derive(Debug, Clone, PartialEq, Error)]
pub enum HstrajError {
    /// A value that must be finite is NaN or infinite.
    #[error("{quantity}{index} must be finite, got {}", Shown(*.value))]
    NotFinite { quantity: &'static str, index: Index, value: f64 },
    /// A value that must be strictly positive is zero or negative.
    #[error("{quantity}{index} must be positive, got {}", Shown(*.value))]
    NotPositive { quantity: &'static str, index: Index, value: f64 },
    /// An array has the wrong length (`hint` says what the length is, e.g. one per joint).
    #[error("{quantity} must have length {expected}{hint}, got {got}")]
    WrongLength { quantity: &'static str, expected: usize, hint: &'static str, got: usize },
    /// Too few via-points or joints: `what` are the rows or columns counted.
    #[error("{quantity} must have at least {minimum} {what}, got {got}")]
    TooFew { quantity: &'static str, what: &'static str, minimum: usize, got: usize },
    /// A parameter outside its allowed range.
    #[error("{quantity}{index} must be in {range}, got {}", Shown(*.value))]
    OutOfRange { quantity: &'static str, index: Index, range: &'static str, value: f64 },
    /// An integer setting outside its allowed range (kept exact: seeds reach 2^64).
    #[error("{quantity} must be in {range}, got {value}")]
    IntegerOutOfRange { quantity: &'static str, range: &'static str, value: i128 },
    /// A sample time outside the motion.
    #[error("t{index} = {} is outside the trajectory's time range [0, {}]", Shown(*.value), Shown(*.duration))]
    OutsideTimeRange { index: Index, value: f64, duration: f64 },
    /// A lower bound that is not below its upper bound.
    #[error("{quantity}{index} = {} must be below {upper_quantity}{index} = {}", Shown(*.value), Shown(*.upper))]
    NotBelow { quantity: &'static str, index: Index, value: f64, upper_quantity: &'static str, upper: f64 },
    /// A value whose magnitude exceeds its limit (a start velocity above the joint's
    /// velocity limit, say).
    #[error("{quantity}{index} = {} exceeds {limit_quantity}{index} = {} in magnitude", Shown(*.value), Shown(*.limit))]
    AboveLimit { quantity: &'static str, index: Index, value: f64, limit_quantity: &'static str, limit: f64 },
    /// A value outside the box it must lie in (a via-point's position outside its
    /// tolerance).
    #[error(
        "{quantity}{index} = {} lies outside [{}, {}], its via-point's tolerance box",
        Shown(*.value), Shown(*.lower), Shown(*.upper)
    )]
    OutsideBox { quantity: &'static str, index: Index, value: f64, lower: f64, upper: f64 },
    /// A name that is not one of the choices.
    #[error("{quantity} must be one of {choices}, got '{got}'")]
    UnknownName { quantity: &'static str, choices: &'static str, got: String },
    /// Two inputs that must agree and do not (a target problem that is not the source's
    /// via-points with more free knots, say).
    #[error("{quantity}: {reason}")]
    Mismatch { quantity: &'static str, reason: String },
    /// A problem that has no solution as posed.
    #[error("{reason}")]
    Infeasible { quantity: &'static str, index: Index, value: Option<f64>, reason: String },
    /// A request whose arrays would take more memory than hstraj allows one request (or than
    /// the machine has). Boxed, so that the error type (in every `Result` of the core) stays
    /// the 80 bytes it was; inline, these seven fields made it 96.
    #[error("{0}")]
    TooLarge(Box<Request>),
    /// The arithmetic left the range of f64 (values too large or too small).
    #[error("numerical overflow: {0}; rescale the units of the waypoints or the limits")]
    Overflow(String),
}

impl HstrajError {
    /// `UnknownName` for `got`, at most its first 100 characters in the message (a name
    /// from a user can be of any length).
    pub fn unknown_name(quantity: &'static str, choices: &'static str, got: &str) -> HstrajError {
        HstrajError::UnknownName { quantity, choices, got: got.chars().take(100).collect() }
    }

    pub fn kind(&self) -> ErrorKind {
        match self {
            HstrajError::Infeasible { .. } => ErrorKind::Infeasible,
            HstrajError::Overflow(_) => ErrorKind::NumericalRange,
            _ => ErrorKind::InvalidArgument,
        }
    }

    /// The input the error is about (`None` for an overflow, which no single input causes).
    pub fn quantity(&self) -> Option<&'static str> {
        match self {
            HstrajError::NotFinite { quantity, .. }
            | HstrajError::NotPositive { quantity, .. }
            | HstrajError::WrongLength { quantity, .. }
            | HstrajError::TooFew { quantity, .. }
            | HstrajError::OutOfRange { quantity, .. }
            | HstrajError::IntegerOutOfRange { quantity, .. }
            | HstrajError::NotBelow { quantity, .. }
            | HstrajError::AboveLimit { quantity, .. }
            | HstrajError::OutsideBox { quantity, .. }
            | HstrajError::UnknownName { quantity, .. }
            | HstrajError::Mismatch { quantity, .. }
            | HstrajError::Infeasible { quantity, .. } => Some(quantity),
            HstrajError::TooLarge(request) => Some(request.quantity),
            HstrajError::OutsideTimeRange { .. } => Some("t"),
            HstrajError::Overflow(_) => None,
        }
    }

    pub fn index(&self) -> Index {
        match self {
            HstrajError::NotFinite { index, .. }
            | HstrajError::NotPositive { index, .. }
            | HstrajError::OutOfRange { index, .. }
            | HstrajError::NotBelow { index, .. }
            | HstrajError::AboveLimit { index, .. }
            | HstrajError::OutsideBox { index, .. }
            | HstrajError::OutsideTimeRange { index, .. }
            | HstrajError::Infeasible { index, .. } => *index,
            _ => Index::None,
        }
    }

    /// The offending value, when it is a number (a length for `WrongLength` and `TooFew`).
    pub fn value(&self) -> Option<f64> {
        match self {
            HstrajError::NotFinite { value, .. }
            | HstrajError::NotPositive { value, .. }
            | HstrajError::OutOfRange { value, .. }
            | HstrajError::NotBelow { value, .. }
            | HstrajError::AboveLimit { value, .. }
            | HstrajError::OutsideBox { value, .. }
            | HstrajError::OutsideTimeRange { value, .. } => Some(*value),
            HstrajError::TooLarge(request) => Some(request.value),
            HstrajError::IntegerOutOfRange { value, .. } => Some(*value as f64),
            HstrajError::WrongLength { got, .. } | HstrajError::TooFew { got, .. } => Some(*got as f64),
            HstrajError::Infeasible { value, .. } => *value,
            HstrajError::UnknownName { .. } | HstrajError::Mismatch { .. } | HstrajError::Overflow(_) => None,
        }
    }
}

pub type Result<T> = std::result::Result<T, HstrajError>;

/// A number in a message as a person reads it: Rust's shortest round-trip form (`95`,
/// `0.7`), but in exponent form outside `[1e-5, 1e16)`, where that form writes out every
/// digit (`1e300` was 301 characters).
pub struct Shown(pub f64);

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let size = self.0.abs();
        if size != 0.0 && size.is_finite() && !(1e-5..1e16).contains(&size) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}

/// A request for memory whose size comes from a user: `quantity = value` asks for `count`
/// items of `what`, `item_bytes` each; `hint` says what to do instead. `check` refuses it
/// above `MAX_REQUEST_BYTES` (`HstrajError::TooLarge`), `allocate` also reserves it
/// fallibly: a size that comes from a user must never abort the process.
#[derive(Debug, Clone, PartialEq)]
pub struct Request {
    pub quantity: &'static str,
    pub value: f64,
    pub count: f64,
    pub what: &'static str,
    pub item_bytes: f64,
    pub hint: &'static str,
}

impl Request {
    pub fn bytes(&self) -> f64 {
        self.count * self.item_bytes
    }

    /// `TooLarge` when the request is above `MAX_REQUEST_BYTES` (NaN, an overflowed count,
    /// is above too).
    pub fn check(&self) -> Result<()> {
        let bytes = self.bytes();
        if bytes.is_nan() || bytes > MAX_REQUEST_BYTES {
            return Err(HstrajError::TooLarge(Box::new(self.clone())));
        }
        Ok(())
    }

    /// An empty vector with room for the `count` items, or `TooLarge`.
    pub fn allocate<T>(&self) -> Result<Vec<T>> {
        self.check()?;
        let mut out = Vec::new();
        out.try_reserve_exact(self.count as usize).map_err(|_| HstrajError::TooLarge(Box::new(self.clone())))?;
        Ok(out)
    }
}

impl fmt::Display for Request {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        // A count past 1e16 in full (a dt of 1e-300 asks for 294 digits of samples) says no
        // more than its exponent.
        let count = if self.count < 1e16 { format!("{:.0}", self.count) } else { format!("{:.1e}", self.count) };
        write!(
            f,
            "{} = {} asks for {} {} ({}), more than the {} one request may take; {}",
            self.quantity,
            Shown(self.value),
            count,
            self.what,
            show_bytes(self.bytes()),
            show_bytes(MAX_REQUEST_BYTES),
            self.hint
        )
    }
}

/// Bytes as a person reads them: `512 B`, `7.9 GB`, `3.4e+12 GB`.
fn show_bytes(bytes: f64) -> String {
    match bytes {
        b if b < 1e3 => format!("{b:.0} B"),
        b if b < 1e6 => format!("{:.1} kB", b / 1e3),
        b if b < 1e9 => format!("{:.1} MB", b / 1e6),
        b if b < 1e6 * 1e9 => format!("{:.1} GB", b / 1e9),
        b => format!("{:.1e} GB", b / 1e9),
    }
}

/// The most memory one request's arrays may take (sampling, exports, a search's memory):
/// far more than any real motion needs, and far less than a machine has, so that a dt or a
/// size given by mistake raises instead of exhausting memory or aborting on a failed
/// allocation.
pub const MAX_REQUEST_BYTES: f64 = 256.0 * 1024.0 * 1024.0;

pub(crate) fn check_finite(quantity: &'static str, index: Index, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(HstrajError::NotFinite { quantity, index, value })
    }
}

pub(crate) fn check_positive(quantity: &'static str, index: Index, value: f64) -> Result<()> {
    check_finite(quantity, index, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(HstrajError::NotPositive { quantity, index, value })
    }
}

/// `value` within `range` (inclusive), or `OutOfRange` with the range written as `label`.
pub(crate) fn check_range(
    quantity: &'static str,
    label: &'static str,
    value: f64,
    range: std::ops::RangeInclusive<f64>,
) -> Result<()> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(HstrajError::OutOfRange { quantity, index: Index::None, range: label, value })
    }
}
