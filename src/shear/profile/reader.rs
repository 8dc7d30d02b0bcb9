//! A serde deserializer over a borrowed [`toml::Value`] whose error is [`Problem`]: what
//! serde reports — an unknown field and the fields allowed there, a missing field, a value
//! of the wrong type — kept as data rather than flattened to text, so the derived structs
//! are the only schema. It reads values as toml's own `Value` deserializer does: integers
//! for floats, strings for unit enum variants, a present value as `Some`.

use serde::de::value::{MapDeserializer, SeqDeserializer};
use serde::de::{self, Deserializer, Expected, IntoDeserializer, Unexpected, Visitor};
use std::fmt::Display;
use toml::{Table, Value};

/// What serde found wrong at one place in the table (the place is tracked by
/// `serde_path_to_error`).
#[derive(Debug, thiserror::Error)]
pub(super) enum Problem {
    #[error("unknown field `{field}`")]
    UnknownField {
        field: String,
        allowed: &'static [&'static str],
    },
    #[error("missing field `{0}`")]
    MissingField(&'static str),
    #[error("found {found}, expected a table")]
    NotATable {
        found: String,
        fields: &'static [&'static str],
    },
    #[error("unknown variant `{value}`")]
    UnknownVariant {
        value: String,
        allowed: &'static [&'static str],
    },
    #[error("{found}, expected {expected}")]
    WrongValue { found: String, expected: String },
    #[error("{0}")]
    Other(String),
}

impl de::Error for Problem {
    fn custom<T: Display>(msg: T) -> Self {
        Problem::Other(msg.to_string())
    }
    fn invalid_type(unexp: Unexpected, exp: &dyn Expected) -> Self {
        wrong(format!("invalid type: {unexp}"), exp)
    }
    fn invalid_value(unexp: Unexpected, exp: &dyn Expected) -> Self {
        wrong(format!("invalid value: {unexp}"), exp)
    }
    fn invalid_length(len: usize, exp: &dyn Expected) -> Self {
        wrong(format!("invalid length {len}"), exp)
    }
    fn unknown_variant(variant: &str, expected: &'static [&'static str]) -> Self {
        Problem::UnknownVariant {
            value: variant.to_string(),
            allowed: expected,
        }
    }
    fn unknown_field(field: &str, expected: &'static [&'static str]) -> Self {
        Problem::UnknownField {
            field: field.to_string(),
            allowed: expected,
        }
    }
    fn missing_field(field: &'static str) -> Self {
        Problem::MissingField(field)
    }
}

fn wrong(found: String, expected: &dyn Expected) -> Problem {
    Problem::WrongValue {
        found,
        expected: expected.to_string(),
    }
}

/// The deserializer for one value; the profile is read from `Reader(&Value::Table(..))`.
pub(super) struct Reader<'a>(pub(super) &'a Value);

impl<'de> IntoDeserializer<'de, Problem> for Reader<'_> {
    type Deserializer = Self;
    fn into_deserializer(self) -> Self {
        self
    }
}

fn visit_table<'de, V: Visitor<'de>>(t: &Table, visitor: V) -> Result<V::Value, Problem> {
    MapDeserializer::new(t.iter().map(|(k, v)| (k.as_str(), Reader(v)))).deserialize_any(visitor)
}

/// A value as serde names it in messages: integer `3`, string "abc".
pub(super) fn unexpected(v: &Value) -> Unexpected<'_> {
    match v {
        Value::String(s) => Unexpected::Str(s),
        Value::Integer(i) => Unexpected::Signed(*i),
        Value::Float(f) => Unexpected::Float(*f),
        Value::Boolean(b) => Unexpected::Bool(*b),
        Value::Datetime(_) => Unexpected::Other("datetime"),
        Value::Array(_) => Unexpected::Seq,
        Value::Table(_) => Unexpected::Map,
    }
}

impl<'de> Deserializer<'de> for Reader<'_> {
    type Error = Problem;

    fn deserialize_any<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Problem> {
        match self.0 {
            Value::String(s) => visitor.visit_str(s),
            Value::Integer(i) => visitor.visit_i64(*i),
            Value::Float(f) => visitor.visit_f64(*f),
            Value::Boolean(b) => visitor.visit_bool(*b),
            Value::Datetime(d) => visitor.visit_string(d.to_string()),
            Value::Array(a) => SeqDeserializer::new(a.iter().map(Reader)).deserialize_any(visitor),
            Value::Table(t) => visit_table(t, visitor),
        }
    }

    /// A value that is there is `Some`; an absent key never reaches the deserializer.
    fn deserialize_option<V: Visitor<'de>>(self, visitor: V) -> Result<V::Value, Problem> {
        visitor.visit_some(self)
    }

    fn deserialize_enum<V: Visitor<'de>>(
        self,
        _name: &'static str,
        _variants: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Problem> {
        match self.0 {
            Value::String(s) => visitor.visit_enum(s.as_str().into_deserializer()),
            _ => self.deserialize_any(visitor),
        }
    }

    /// A struct must be a table; otherwise say so with the fields it would take.
    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        visitor: V,
    ) -> Result<V::Value, Problem> {
        match self.0 {
            Value::Table(t) => visit_table(t, visitor),
            other => Err(Problem::NotATable {
                found: unexpected(other).to_string(),
                fields,
            }),
        }
    }

    fn deserialize_newtype_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        visitor: V,
    ) -> Result<V::Value, Problem> {
        visitor.visit_newtype_struct(self)
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        unit unit_struct seq tuple tuple_struct map identifier ignored_any
    }
}
