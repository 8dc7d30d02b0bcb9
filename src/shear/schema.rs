//! The schema fingerprint of a checkpoint's payload: a hash of the names and types of the
//! structs (and enum variants) a value is made of, as serde's derives describe them.
//!
//! postcard writes values, not names: a struct whose fields were renamed, reordered or
//! swapped for others of the same wire shape decodes silently into the wrong fields. The
//! checkpoint header stores the fingerprint of the payload written, and a reader
//! compares it with the fingerprint of the value it decoded, described by its own
//! structs: a changed layout is refused by name instead of read wrong.
//!
//! The description is data-independent where the types are (every struct's name with its
//! fields' names and kinds, once each) and otherwise follows the value (the variants and
//! the `Some` options present, the structs inside non-empty sequences), which is the same
//! for the value written and the value read back from it. It walks the value as
//! serializing it would, with no allocation per number.

use std::collections::{BTreeSet, HashSet};
use std::fmt;

use serde::ser::{self, Serialize};

/// The fingerprint of `value`'s layout (FNV-1a, 64 bits, over its sorted description).
pub fn fingerprint<T: Serialize + ?Sized>(value: &T) -> u64 {
    let mut shape = Shape::default();
    // The walk itself cannot fail; a value whose own `Serialize` errs is described as far
    // as it went, and postcard refuses it anyway.
    let _ = value.serialize(&mut shape);
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for line in &shape.lines {
        for b in line.bytes().chain([b'\n']) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

/// What the walk has seen: one line per struct or variant layout.
#[derive(Default)]
struct Shape {
    lines: BTreeSet<String>,
    seen: HashSet<(&'static str, &'static str)>,
}

/// Never raised: the walk has no failure of its own.
#[derive(Debug)]
struct Never;

impl fmt::Display for Never {
    fn fmt(&self, f: &mut fmt::Formatter) -> fmt::Result {
        f.write_str("a value's Serialize failed")
    }
}

impl std::error::Error for Never {}

impl ser::Error for Never {
    fn custom<M: fmt::Display>(_: M) -> Self {
        Never
    }
}

type Kind = &'static str;

/// A struct, tuple struct or variant being walked: its fields' names and kinds, kept only
/// the first time its layout is seen.
struct Fields<'a> {
    shape: &'a mut Shape,
    name: Kind,
    variant: Kind,
    fields: Option<Vec<String>>,
}

impl<'a> Fields<'a> {
    fn new(shape: &'a mut Shape, name: Kind, variant: Kind) -> Self {
        let first = shape.seen.insert((name, variant));
        Self {
            shape,
            name,
            variant,
            fields: first.then(Vec::new),
        }
    }

    fn field<T: Serialize + ?Sized>(&mut self, key: Kind, value: &T) -> Result<(), Never> {
        let kind = value.serialize(&mut *self.shape)?;
        if let Some(f) = &mut self.fields {
            f.push(format!("{key}:{kind}"));
        }
        Ok(())
    }

    fn end(self) -> Result<Kind, Never> {
        if let Some(f) = self.fields {
            self.shape.lines.insert(format!(
                "{}::{}{{{}}}",
                self.name,
                self.variant,
                f.join(",")
            ));
        }
        Ok(self.name)
    }
}

/// A sequence, tuple or map: its elements are walked, their kinds not kept (a sequence's
/// length is data).
struct Elements<'a>(&'a mut Shape, Kind);

macro_rules! primitive {
    ($($method:ident: $t:ty => $kind:literal),* $(,)?) => {
        $(fn $method(self, _: $t) -> Result<Kind, Never> { Ok($kind) })*
    };
}

impl<'a> ser::Serializer for &'a mut Shape {
    type Ok = Kind;
    type Error = Never;
    type SerializeSeq = Elements<'a>;
    type SerializeTuple = Elements<'a>;
    type SerializeTupleStruct = Fields<'a>;
    type SerializeTupleVariant = Fields<'a>;
    type SerializeMap = Elements<'a>;
    type SerializeStruct = Fields<'a>;
    type SerializeStructVariant = Fields<'a>;

    primitive! {
        serialize_bool: bool => "bool", serialize_i8: i8 => "i8", serialize_i16: i16 => "i16",
        serialize_i32: i32 => "i32", serialize_i64: i64 => "i64", serialize_i128: i128 => "i128",
        serialize_u8: u8 => "u8", serialize_u16: u16 => "u16", serialize_u32: u32 => "u32",
        serialize_u64: u64 => "u64", serialize_u128: u128 => "u128", serialize_f32: f32 => "f32",
        serialize_f64: f64 => "f64", serialize_char: char => "char", serialize_str: &str => "str",
        serialize_bytes: &[u8] => "bytes",
    }

    fn serialize_none(self) -> Result<Kind, Never> {
        Ok("option")
    }
    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Kind, Never> {
        v.serialize(self)?;
        Ok("option")
    }
    fn serialize_unit(self) -> Result<Kind, Never> {
        Ok("unit")
    }
    fn serialize_unit_struct(self, name: Kind) -> Result<Kind, Never> {
        Ok(name)
    }
    fn serialize_unit_variant(self, name: Kind, i: u32, variant: Kind) -> Result<Kind, Never> {
        self.lines.insert(format!("{name}::{variant}#{i}"));
        Ok(name)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        name: Kind,
        v: &T,
    ) -> Result<Kind, Never> {
        let mut f = Fields::new(self, name, "");
        f.field("0", v)?;
        f.end()
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        name: Kind,
        i: u32,
        variant: Kind,
        v: &T,
    ) -> Result<Kind, Never> {
        self.lines.insert(format!("{name}::{variant}#{i}"));
        let mut f = Fields::new(self, name, variant);
        f.field("0", v)?;
        f.end()
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Elements<'a>, Never> {
        Ok(Elements(self, "seq"))
    }
    fn serialize_tuple(self, _: usize) -> Result<Elements<'a>, Never> {
        Ok(Elements(self, "tuple"))
    }
    fn serialize_tuple_struct(self, name: Kind, _: usize) -> Result<Fields<'a>, Never> {
        Ok(Fields::new(self, name, ""))
    }
    fn serialize_tuple_variant(
        self,
        name: Kind,
        i: u32,
        variant: Kind,
        _: usize,
    ) -> Result<Fields<'a>, Never> {
        self.lines.insert(format!("{name}::{variant}#{i}"));
        Ok(Fields::new(self, name, variant))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Elements<'a>, Never> {
        Ok(Elements(self, "map"))
    }
    fn serialize_struct(self, name: Kind, _: usize) -> Result<Fields<'a>, Never> {
        Ok(Fields::new(self, name, ""))
    }
    fn serialize_struct_variant(
        self,
        name: Kind,
        i: u32,
        variant: Kind,
        _: usize,
    ) -> Result<Fields<'a>, Never> {
        self.lines.insert(format!("{name}::{variant}#{i}"));
        Ok(Fields::new(self, name, variant))
    }
}

impl ser::SerializeSeq for Elements<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        v.serialize(&mut *self.0).map(drop)
    }
    fn end(self) -> Result<Kind, Never> {
        Ok(self.1)
    }
}

impl ser::SerializeTuple for Elements<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_element<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        v.serialize(&mut *self.0).map(drop)
    }
    fn end(self) -> Result<Kind, Never> {
        Ok(self.1)
    }
}

impl ser::SerializeMap for Elements<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, k: &T) -> Result<(), Never> {
        k.serialize(&mut *self.0).map(drop)
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        v.serialize(&mut *self.0).map(drop)
    }
    fn end(self) -> Result<Kind, Never> {
        Ok(self.1)
    }
}

impl ser::SerializeTupleStruct for Fields<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        self.field("_", v)
    }
    fn end(self) -> Result<Kind, Never> {
        Fields::end(self)
    }
}

impl ser::SerializeTupleVariant for Fields<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, v: &T) -> Result<(), Never> {
        self.field("_", v)
    }
    fn end(self) -> Result<Kind, Never> {
        Fields::end(self)
    }
}

impl ser::SerializeStruct for Fields<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: Kind, v: &T) -> Result<(), Never> {
        self.field(key, v)
    }
    fn skip_field(&mut self, key: Kind) -> Result<(), Never> {
        if let Some(f) = &mut self.fields {
            f.push(format!("{key}:skipped"));
        }
        Ok(())
    }
    fn end(self) -> Result<Kind, Never> {
        Fields::end(self)
    }
}

impl ser::SerializeStructVariant for Fields<'_> {
    type Ok = Kind;
    type Error = Never;
    fn serialize_field<T: Serialize + ?Sized>(&mut self, key: Kind, v: &T) -> Result<(), Never> {
        self.field(key, v)
    }
    fn end(self) -> Result<Kind, Never> {
        Fields::end(self)
    }
}

#[cfg(test)]
mod tests {
    use super::fingerprint;
    use serde::Serialize;

    #[derive(Serialize)]
    struct A {
        x: f64,
        y: f64,
        inner: Vec<Inner>,
    }
    #[derive(Serialize)]
    struct Swapped {
        y: f64,
        x: f64,
        inner: Vec<Inner>,
    }
    #[derive(Serialize)]
    #[serde(rename = "A")]
    struct Retyped {
        x: f64,
        y: u64,
        inner: Vec<Inner>,
    }
    #[derive(Serialize)]
    #[serde(rename = "A")]
    struct Renamed {
        x: f64,
        z: f64,
        inner: Vec<Inner>,
    }
    #[derive(Serialize)]
    struct Inner {
        k: u32,
    }

    #[test]
    fn a_changed_layout_changes_the_fingerprint_and_the_data_does_not() {
        let a = |x: f64, n: usize| A {
            x,
            y: 2.0,
            inner: (0..n).map(|k| Inner { k: k as u32 }).collect(),
        };
        // The same layout, other numbers and lengths: the same fingerprint.
        assert_eq!(fingerprint(&a(1.0, 3)), fingerprint(&a(-7.5, 9)));
        let base = fingerprint(&a(1.0, 3));
        let inner = || vec![Inner { k: 1 }];
        let swapped = Swapped {
            y: 2.0,
            x: 1.0,
            inner: inner(),
        };
        let retyped = Retyped {
            x: 1.0,
            y: 2,
            inner: inner(),
        };
        let renamed = Renamed {
            x: 1.0,
            z: 2.0,
            inner: inner(),
        };
        for (what, other) in [
            ("swapped", fingerprint(&swapped)),
            ("retyped", fingerprint(&retyped)),
            ("renamed", fingerprint(&renamed)),
        ] {
            assert_ne!(other, base, "{what}");
        }
    }
}
