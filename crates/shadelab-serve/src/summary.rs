//! A report's summary without writing the whole report: its top-level fields are visited one
//! by one (a serializer that collects them), each field's JSON kind is found by a serializer
//! that writes nothing (`Kind`), and only the kept fields are written as `serde_json` writes
//! them and read back. The lists (per-edge, per-pixel, per-triangle records), which are most of a
//! report's text, are never written.
//!
//! The result is the one reading the kept fields back from the report's whole JSON text gives
//! ([`summary_through_text`], which this module's tests and the view's tests compare it with):
//! a field's text inside a struct's JSON is the text `serde_json::to_string` writes for the
//! field alone (the same compact writer), so the kept text, its length and the value read back
//! are the same.

use serde::Serialize;
use serde::ser::{self, Impossible};
use serde_json::{Map, Value};
use std::collections::BTreeMap;

/// Largest serialized object kept in a measure's summary (bytes): the summary carries the
/// report's scalar fields and its small objects (peaks, map summaries), not its per-edge or
/// per-pixel lists.
pub const MAX_SUMMARY_OBJECT_BYTES: usize = 2048;

/// A report's summary: its scalar fields and small objects (per-edge, per-pixel and other lists
/// dropped), exactly as its JSON has them. A report that is not a struct (not written field by
/// field) is summarised through its whole text, as is one whose kept field fails to be written
/// (then `Null`, as the whole text would fail); a dropped list is never written, so its failure
/// would go unnoticed (the reports' lists hold plain numbers and records, which cannot fail).
pub fn summary<T: Serialize + ?Sized>(report: &T) -> Value {
    match report.serialize(Fields) {
        Ok(kept) => kept,
        Err(_) => summary_through_text(report),
    }
}

/// [`summary`] as the report's whole JSON text read back, keeping only the fields whose text is
/// not a list and, for an object, at most [`MAX_SUMMARY_OBJECT_BYTES`] long (`Null` when the
/// report cannot be written or is not an object).
pub fn summary_through_text<T: Serialize + ?Sized>(report: &T) -> Value {
    let Ok(text) = serde_json::to_string(report) else {
        return Value::Null;
    };
    let Ok(fields) = serde_json::from_str::<BTreeMap<String, &serde_json::value::RawValue>>(&text)
    else {
        return Value::Null;
    };
    let mut kept = Map::new();
    for (k, raw) in fields {
        if let Some(v) = kept_value(raw.get()) {
            kept.insert(k, v);
        }
    }
    Value::Object(kept)
}

/// The value of a field whose JSON text is `text`, when the summary keeps it.
fn kept_value(text: &str) -> Option<Value> {
    let keep = match text.as_bytes().first() {
        Some(b'[') => false,
        Some(b'{') => text.len() <= MAX_SUMMARY_OBJECT_BYTES,
        _ => true,
    };
    if keep {
        serde_json::from_str(text).ok()
    } else {
        None
    }
}

/// The first character of a value's JSON text as `serde_json` writes it: a list (`[`), an
/// object (`{`) or anything else.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Kind {
    List,
    Object,
    Other,
}

/// Why the collector gave up on a report: it is not a struct, or a kept field failed to write.
type Error = serde_json::Error;

fn not_a_struct() -> Error {
    ser::Error::custom("the summary collects the fields of a struct")
}

/// The top-level serializer: a struct's fields, each written only when kept.
struct Fields;

/// The fields kept so far (sorted by name, the later of two equal names winning, as reading the
/// text into a map does).
struct Collect(BTreeMap<&'static str, Value>);

impl ser::SerializeStruct for Collect {
    type Ok = Value;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        key: &'static str,
        value: &T,
    ) -> Result<(), Error> {
        let kind = value.serialize(KindOf).unwrap_or(Kind::Other);
        if kind == Kind::List {
            self.0.remove(key);
            return Ok(());
        }
        let text = serde_json::to_string(value)?;
        match kept_value(&text) {
            Some(v) => {
                self.0.insert(key, v);
            }
            None => {
                self.0.remove(key);
            }
        }
        Ok(())
    }
    fn end(self) -> Result<Value, Error> {
        Ok(Value::Object(
            self.0.into_iter().map(|(k, v)| (k.to_owned(), v)).collect(),
        ))
    }
}

macro_rules! refuse {
    ($($name:ident($($arg:ty),*)),* $(,)?) => {
        $(fn $name(self, $(_: $arg),*) -> Result<Value, Error> { Err(not_a_struct()) })*
    };
}

impl ser::Serializer for Fields {
    type Ok = Value;
    type Error = Error;
    type SerializeSeq = Impossible<Value, Error>;
    type SerializeTuple = Impossible<Value, Error>;
    type SerializeTupleStruct = Impossible<Value, Error>;
    type SerializeTupleVariant = Impossible<Value, Error>;
    type SerializeMap = Impossible<Value, Error>;
    type SerializeStruct = Collect;
    type SerializeStructVariant = Impossible<Value, Error>;

    refuse!(
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
        serialize_char(char),
        serialize_str(&str),
        serialize_bytes(&[u8]),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );

    fn serialize_some<T: Serialize + ?Sized>(self, _: &T) -> Result<Value, Error> {
        Err(not_a_struct())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: &T,
    ) -> Result<Value, Error> {
        Err(not_a_struct())
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Value, Error> {
        Err(not_a_struct())
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Self::SerializeSeq, Error> {
        Err(not_a_struct())
    }
    fn serialize_tuple(self, _: usize) -> Result<Self::SerializeTuple, Error> {
        Err(not_a_struct())
    }
    fn serialize_tuple_struct(
        self,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleStruct, Error> {
        Err(not_a_struct())
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeTupleVariant, Error> {
        Err(not_a_struct())
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, Error> {
        Err(not_a_struct())
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Collect, Error> {
        Ok(Collect(BTreeMap::new()))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Self::SerializeStructVariant, Error> {
        Err(not_a_struct())
    }
}

/// A serializer that writes nothing and says what kind of JSON text `serde_json` would write
/// for the value: `Some(x)` and a newtype struct are written as their content, bytes as a list
/// of numbers, a newtype variant and a struct variant as an object, a unit variant as a string.
struct KindOf;

/// The compound serializers of [`KindOf`]: every element is ignored.
struct Ignore(Kind);

macro_rules! kind {
    ($kind:expr; $($name:ident($($arg:ty),*)),* $(,)?) => {
        $(fn $name(self, $(_: $arg),*) -> Result<Kind, Error> { Ok($kind) })*
    };
}

impl ser::Serializer for KindOf {
    type Ok = Kind;
    type Error = Error;
    type SerializeSeq = Ignore;
    type SerializeTuple = Ignore;
    type SerializeTupleStruct = Ignore;
    type SerializeTupleVariant = Ignore;
    type SerializeMap = Ignore;
    type SerializeStruct = Ignore;
    type SerializeStructVariant = Ignore;

    kind!(Kind::Other;
        serialize_bool(bool),
        serialize_i8(i8),
        serialize_i16(i16),
        serialize_i32(i32),
        serialize_i64(i64),
        serialize_u8(u8),
        serialize_u16(u16),
        serialize_u32(u32),
        serialize_u64(u64),
        serialize_f32(f32),
        serialize_f64(f64),
        serialize_char(char),
        serialize_str(&str),
        serialize_none(),
        serialize_unit(),
        serialize_unit_struct(&'static str),
        serialize_unit_variant(&'static str, u32, &'static str),
    );
    kind!(Kind::List; serialize_bytes(&[u8]));

    fn serialize_some<T: Serialize + ?Sized>(self, v: &T) -> Result<Kind, Error> {
        v.serialize(self)
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        v: &T,
    ) -> Result<Kind, Error> {
        v.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: &T,
    ) -> Result<Kind, Error> {
        Ok(Kind::Object)
    }
    fn serialize_seq(self, _: Option<usize>) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::List))
    }
    fn serialize_tuple(self, _: usize) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::List))
    }
    fn serialize_tuple_struct(self, _: &'static str, _: usize) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::List))
    }
    fn serialize_tuple_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::Object))
    }
    fn serialize_map(self, _: Option<usize>) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::Object))
    }
    fn serialize_struct(self, _: &'static str, _: usize) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::Object))
    }
    fn serialize_struct_variant(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        _: usize,
    ) -> Result<Ignore, Error> {
        Ok(Ignore(Kind::Object))
    }
}

/// The compound serializers of `Ignore` whose one method takes a value: it is ignored.
macro_rules! ignore_values {
    ($($trait:ident::$method:ident),* $(,)?) => {$(
        impl ser::$trait for Ignore {
            type Ok = Kind;
            type Error = Error;
            fn $method<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Error> {
                Ok(())
            }
            fn end(self) -> Result<Kind, Error> {
                Ok(self.0)
            }
        }
    )*};
}

ignore_values!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field,
);

impl ser::SerializeMap for Ignore {
    type Ok = Kind;
    type Error = Error;
    fn serialize_key<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Error> {
        Ok(())
    }
    fn serialize_value<T: Serialize + ?Sized>(&mut self, _: &T) -> Result<(), Error> {
        Ok(())
    }
    fn end(self) -> Result<Kind, Error> {
        Ok(self.0)
    }
}

impl ser::SerializeStruct for Ignore {
    type Ok = Kind;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _: &'static str,
        _: &T,
    ) -> Result<(), Error> {
        Ok(())
    }
    fn end(self) -> Result<Kind, Error> {
        Ok(self.0)
    }
}

impl ser::SerializeStructVariant for Ignore {
    type Ok = Kind;
    type Error = Error;
    fn serialize_field<T: Serialize + ?Sized>(
        &mut self,
        _: &'static str,
        _: &T,
    ) -> Result<(), Error> {
        Ok(())
    }
    fn end(self) -> Result<Kind, Error> {
        Ok(self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde::Serialize;
    use std::collections::HashMap;

    #[derive(Serialize)]
    struct Inner {
        a: f32,
        b: Option<f64>,
    }

    #[derive(Serialize)]
    struct Wrap(Vec<u32>);

    #[derive(Serialize)]
    enum E {
        Unit,
        New(u32),
        Tuple(u32, u32),
        Struct { x: f32 },
    }

    #[derive(Serialize)]
    struct Report {
        name: String,
        x: f32,
        y: f64,
        nan: f64,
        n: usize,
        flag: bool,
        none: Option<Vec<u32>>,
        some_list: Option<Vec<u32>>,
        some_scalar: Option<f32>,
        list: Vec<f32>,
        wrapped: Wrap,
        pair: (f32, f32),
        array: [u8; 3],
        small: Inner,
        big: HashMap<String, Vec<f64>>,
        small_map: BTreeMap<String, u32>,
        unit: E,
        newtype: E,
        tuple: E,
        strukt: E,
        #[serde(skip_serializing_if = "Option::is_none")]
        skipped: Option<u32>,
        #[serde(rename = "renamed key")]
        renamed: u8,
        #[serde(serialize_with = "as_bytes")]
        bytes: Vec<u8>,
    }

    fn as_bytes<S: serde::Serializer>(v: &[u8], s: S) -> Result<S::Ok, S::Error> {
        s.serialize_bytes(v)
    }

    fn report() -> Report {
        let big: HashMap<String, Vec<f64>> = [("k".to_string(), vec![0.1f64; 1000])].into();
        Report {
            name: "a \"name\"\n".into(),
            x: 0.1,
            y: 1.0 / 3.0,
            nan: f64::NAN,
            n: 7,
            flag: true,
            none: None,
            some_list: Some(vec![1, 2]),
            some_scalar: Some(2.5e-7),
            list: vec![0.3; 10],
            wrapped: Wrap(vec![4]),
            pair: (1.0, 2.0),
            array: [1, 2, 3],
            small: Inner {
                a: 0.7,
                b: Some(1e300),
            },
            big,
            small_map: [("z".to_string(), 1), ("a".to_string(), 2)].into(),
            unit: E::Unit,
            newtype: E::New(3),
            tuple: E::Tuple(1, 2),
            strukt: E::Struct { x: 0.2 },
            skipped: None,
            renamed: 9,
            bytes: vec![1, 2],
        }
    }

    #[test]
    fn the_collected_summary_is_the_one_through_the_whole_text() {
        let r = report();
        let fast = summary(&r);
        let slow = summary_through_text(&r);
        assert_eq!(
            serde_json::to_string(&fast).unwrap(),
            serde_json::to_string(&slow).unwrap()
        );
        // Lists (also inside an option, a newtype, a tuple or bytes) and the large object are
        // dropped; scalars, null, small objects and variants kept.
        let keys: Vec<&str> = fast.as_object().unwrap().keys().map(|k| &**k).collect();
        assert_eq!(
            keys,
            [
                "flag",
                "n",
                "name",
                "nan",
                "newtype",
                "none",
                "renamed key",
                "small",
                "small_map",
                "some_scalar",
                "strukt",
                "tuple",
                "unit",
                "x",
                "y"
            ]
        );
        // The `f32` 0.1 as the CLI's JSON text has it: its shortest decimal, read back.
        assert_eq!(fast["x"], serde_json::from_str::<Value>("0.1").unwrap());
        assert_ne!(fast["x"], serde_json::json!(0.1f32 as f64));
    }

    #[test]
    fn a_report_that_is_not_a_struct_is_summarised_through_its_text() {
        let m: BTreeMap<&str, Vec<u32>> = [("a", vec![1])].into();
        assert_eq!(summary(&m), summary_through_text(&m));
        assert_eq!(summary(&3u32), Value::Null);
    }
}
