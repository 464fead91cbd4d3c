//! The one error for a configuration value that is not valid, whatever table it is in: the
//! field's path as the user writes it (`soil.layers[1].depth`, `train.speed_kmh`), the value
//! given, and what would be valid.

use std::fmt;

/// A configuration field with an invalid value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub struct FieldError {
    /// Path of the field in its file (`track.sleeper_spacing`, `receivers[2].name`).
    pub field: String,
    /// The value as given; `None` where the field is missing or the value is the message's
    /// subject (a name defined twice).
    pub value: Option<String>,
    /// What is wrong and what would be valid.
    pub what: String,
}

impl FieldError {
    /// `field = value: what`.
    pub fn new(
        field: impl Into<String>,
        value: impl fmt::Display,
        what: impl Into<String>,
    ) -> Self {
        Self {
            field: field.into(),
            value: Some(value.to_string()),
            what: what.into(),
        }
    }

    /// `field: what`, for a missing field or one whose message names its value itself.
    pub fn about(field: impl Into<String>, what: impl Into<String>) -> Self {
        Self {
            field: field.into(),
            value: None,
            what: what.into(),
        }
    }
}

impl fmt::Display for FieldError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.value {
            Some(v) => write!(f, "{} = {v}: {}", self.field, self.what),
            None => write!(f, "{}: {}", self.field, self.what),
        }
    }
}
