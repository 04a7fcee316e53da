//! A parameter a user set, checked: the one error every parameter struct validates to.

use thiserror::Error;

/// A parameter a user set to a value the law cannot use.
#[derive(Debug, Clone, PartialEq, Error)]
#[error("{name} = {}: {reason}", compact(*.value))]
pub struct ParamError {
    pub name: &'static str,
    pub value: f64,
    pub reason: &'static str,
}

/// A number as a user would type it: plain, or in exponent form when it is very large or
/// very small (1e300, not three hundred digits).
pub fn compact(x: f64) -> String {
    let a = x.abs();
    if a != 0.0 && a.is_finite() && !(1e-4..1e7).contains(&a) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

impl ParamError {
    /// Ok when `value` is finite and passes `ok`, else an error naming the parameter.
    pub fn check(
        name: &'static str,
        value: f64,
        ok: impl Fn(f64) -> bool,
        reason: &'static str,
    ) -> Result<(), ParamError> {
        if value.is_finite() && ok(value) {
            Ok(())
        } else {
            Err(ParamError {
                name,
                value,
                reason,
            })
        }
    }
}
