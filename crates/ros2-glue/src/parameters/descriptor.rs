//! What a parameter is: its bounds, its descriptor, its declaration.

use ros2_client::ParameterValue;

/// Bounds of a numeric parameter, as `rcl_interfaces/ParameterDescriptor`
/// states them (`step` 0: any value in between).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Range {
    /// `floating_point_range`, for a double.
    Floating {
        /// Smallest value.
        from: f64,
        /// Largest value.
        to: f64,
        /// Granularity from `from` (0: none).
        step: f64,
    },
    /// `integer_range`, for an integer.
    Integer {
        /// Smallest value.
        from: i64,
        /// Largest value.
        to: i64,
        /// Granularity from `from` (0: none).
        step: u64,
    },
}

impl Range {
    /// A continuous double range.
    pub fn floating(from: f64, to: f64) -> Self {
        Range::Floating {
            from,
            to,
            step: 0.0,
        }
    }

    /// Why `value` is outside, or `None` when it is inside (or not a number
    /// of this range's kind, which the type check catches).
    pub(super) fn violation(&self, name: &str, value: &ParameterValue) -> Option<String> {
        match (*self, value) {
            (Range::Floating { from, to, step }, ParameterValue::Double(v)) => {
                let v = *v;
                let inside = v >= from && v <= to;
                let on_step = step <= 0.0 || {
                    let k = ((v - from) / step).round();
                    (from + k * step - v).abs() <= 1e-9 * step.max(v.abs())
                };
                if !v.is_finite() {
                    Some(format!(
                        "`{name}` = {v} must be finite, >= {from} and <= {to}"
                    ))
                } else if !inside {
                    Some(format!(
                        "`{name}` = {v} is out of range: must be >= {from} and <= {to}"
                    ))
                } else if !on_step {
                    Some(format!(
                        "`{name}` = {v} is not on the steps of {step} from {from}"
                    ))
                } else {
                    None
                }
            }
            (Range::Integer { from, to, step }, ParameterValue::Integer(v)) => {
                let v = *v;
                if v < from || v > to {
                    Some(format!(
                        "`{name}` = {v} is out of range: must be >= {from} and <= {to}"
                    ))
                } else if step > 0 && (i128::from(v) - i128::from(from)) % i128::from(step) != 0 {
                    Some(format!(
                        "`{name}` = {v} is not on the steps of {step} from {from}"
                    ))
                } else {
                    None
                }
            }
            _ => None,
        }
    }
}

/// What `ros2 param describe` shows of a parameter besides its name and
/// type.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Descriptor {
    /// What it is for.
    pub description: String,
    /// Rules a range cannot express (plain text).
    pub additional_constraints: String,
    /// Set once at start, refused afterwards.
    pub read_only: bool,
    /// Bounds of a number.
    pub range: Option<Range>,
}

impl Descriptor {
    /// A settable parameter described by `description`.
    pub fn new(description: impl Into<String>) -> Self {
        Self {
            description: description.into(),
            ..Self::default()
        }
    }

    /// Read-only from now on.
    pub fn read_only(mut self) -> Self {
        self.read_only = true;
        self
    }

    /// With bounds.
    pub fn range(mut self, range: Range) -> Self {
        self.range = Some(range);
        self
    }

    /// With further rules in words.
    pub fn constraints(mut self, text: impl Into<String>) -> Self {
        self.additional_constraints = text.into();
        self
    }
}

/// One declared parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Declaration {
    /// Its name (dots separate namespaces, as in rclcpp).
    pub name: String,
    /// Its value at start; the type is fixed by it.
    pub value: ParameterValue,
    /// Its descriptor.
    pub descriptor: Descriptor,
}
