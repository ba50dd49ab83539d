//! What a percept is made of, told to learners up front: named fields, each with a shape, a
//! dtype and a unit. A percept's values are its fields' values concatenated in order (an
//! array field row-major), so a learner that only wants numbers can keep treating a
//! [`Percept`](super::Percept) as one vector, and one that wants images can cut it up.
//! Protocol 2 ([`encode_percept`]) sends each field by name: a short one as JSON numbers, a
//! long one as base64 of little-endian float32.

use base64::Engine as _;
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};

/// Fields with more values than this are sent as base64 of float32 in protocol 2; shorter
/// ones as plain JSON numbers.
pub const JSON_MAX_VALUES: usize = 16;

/// One named part of a percept.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Field {
    /// Its name (`h_mm`, `height_mm`).
    pub name: String,
    /// Its shape: `[]` for one number, `[64, 64]` for an image, `[256, 3]` for points.
    pub shape: Vec<usize>,
    /// Its unit (`mm`, `deg`, `N`, `1` for a pure number).
    pub unit: String,
}

impl Field {
    /// A field of one number.
    pub fn scalar(name: &str, unit: &str) -> Self {
        Field { name: name.into(), shape: Vec::new(), unit: unit.into() }
    }

    /// An array field.
    pub fn array(name: &str, shape: &[usize], unit: &str) -> Self {
        Field { name: name.into(), shape: shape.to_vec(), unit: unit.into() }
    }

    /// A scalar field named with its unit as a suffix (`h_mm` → mm, `theta_deg` → deg,
    /// `grip_force_n` → N, anything else a pure number).
    pub fn from_name(name: &str) -> Self {
        Field::scalar(name, unit_of(name))
    }

    /// How many numbers it holds (1 for a scalar).
    pub fn len(&self) -> usize {
        self.shape.iter().product()
    }

    /// Whether it holds no numbers (a dimension of size 0).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether it is one number.
    pub fn is_scalar(&self) -> bool {
        self.shape.is_empty()
    }

    /// How protocol 2 sends it: `json` (numbers) or `base64` (little-endian float32).
    pub fn encoding(&self) -> &'static str {
        if self.len() > JSON_MAX_VALUES {
            "base64"
        } else {
            "json"
        }
    }

    /// The dtype a learner receives: `float32` for base64 fields, `float64` otherwise.
    pub fn dtype(&self) -> &'static str {
        if self.encoding() == "base64" {
            "float32"
        } else {
            "float64"
        }
    }

    /// Its entry in `hello`'s `percept_spec`.
    pub fn spec_json(&self) -> Value {
        json!({"name": self.name, "shape": self.shape, "dtype": self.dtype(), "unit": self.unit, "encoding": self.encoding()})
    }
}

/// The unit a name's suffix gives (`_mm`, `_deg`, `_n`), `1` without one.
pub fn unit_of(name: &str) -> &'static str {
    match name.rsplit_once('_').map(|(_, s)| s) {
        Some("mm") => "mm",
        Some("deg") => "deg",
        Some("n") => "N",
        _ => "1",
    }
}

/// Scalar fields named `names` (the percept of every task before percept levels).
pub fn scalar_fields(names: &[String]) -> Vec<Field> {
    names.iter().map(|n| Field::from_name(n)).collect()
}

/// The number of values a percept of `fields` holds.
pub fn values_len(fields: &[Field]) -> usize {
    fields.iter().map(Field::len).sum()
}

/// The flat names of a percept of `fields`, one per value: a scalar's own name, an array's
/// element as `name[i,j]` (the columns of a trial log).
pub fn flat_names(fields: &[Field]) -> Vec<String> {
    let mut names = Vec::with_capacity(values_len(fields));
    for f in fields {
        if f.is_scalar() {
            names.push(f.name.clone());
            continue;
        }
        for flat in 0..f.len() {
            let mut index = Vec::with_capacity(f.shape.len());
            let mut rest = flat;
            for &d in f.shape.iter().rev() {
                index.push(rest % d.max(1));
                rest /= d.max(1);
            }
            let index: Vec<String> = index.iter().rev().map(usize::to_string).collect();
            names.push(format!("{}[{}]", f.name, index.join(",")));
        }
    }
    names
}

/// The `percept` of a protocol-2 message: an object with one entry per field, a number, a
/// list of numbers, or a base64 string of little-endian float32 (see [`Field::encoding`]).
/// `values` shorter than the fields leave the missing ones out (never happens for a percept
/// a host made; a host checks the length before).
pub fn encode_percept(fields: &[Field], values: &[f64]) -> Value {
    let mut map = Map::new();
    let mut at = 0;
    for f in fields {
        let end = (at + f.len()).min(values.len());
        let part = &values[at.min(end)..end];
        at = end;
        let value = match f.encoding() {
            "base64" => {
                let bytes: Vec<u8> = part.iter().flat_map(|&v| (v as f32).to_le_bytes()).collect();
                Value::String(base64::engine::general_purpose::STANDARD.encode(bytes))
            }
            _ if f.is_scalar() => part.first().map_or(Value::Null, |&v| json!(v)),
            _ => json!(part),
        };
        map.insert(f.name.clone(), value);
    }
    Value::Object(map)
}

/// The names a trial log keeps of a percept of `fields`: its scalar fields' (an array
/// field, a range image of 8192 numbers, would make every row of `trials.csv` that long).
pub fn logged_names(fields: &[Field]) -> Vec<String> {
    flat_names(&fields.iter().filter(|f| f.is_scalar()).cloned().collect::<Vec<_>>())
}

/// The values a trial log keeps of `percept` (of `fields`): its scalar fields', in order; the
/// whole percept where it does not match the fields.
pub fn logged_values(fields: &[Field], percept: &super::Percept) -> super::Percept {
    if fields.iter().all(Field::is_scalar) || values_len(fields) != percept.0.len() {
        return percept.clone();
    }
    let mut kept = Vec::new();
    let mut at = 0;
    for f in fields {
        if f.is_scalar() {
            kept.push(percept.0[at]);
        }
        at += f.len();
    }
    super::Percept(kept)
}

/// `hello`'s `action_spec`: every action attribute is one number (shape `[]`, float64) with
/// its unit and bounds.
pub fn action_spec(space: &super::ActionSpace) -> Value {
    let entries: Vec<Value> = (0..space.dim())
        .map(|i| {
            let name = &space.names[i];
            json!({"name": name, "shape": [], "dtype": "float64", "unit": unit_of(name), "low": space.low[i], "high": space.high[i]})
        })
        .collect();
    Value::Array(entries)
}

/// `hello`'s `percept_spec`.
pub fn percept_spec(fields: &[Field]) -> Value {
    Value::Array(fields.iter().map(Field::spec_json).collect())
}

/// Why a learner speaking protocol 1 (flat arrays of numbers) cannot be shown a percept of
/// `fields`, or `None` where every field is a number.
pub fn v1_refusal(fields: &[Field]) -> Option<String> {
    let arrays: Vec<String> = fields
        .iter()
        .filter(|f| !f.is_scalar())
        .map(|f| format!("{} {} {}", f.name, f.shape.iter().map(usize::to_string).collect::<Vec<_>>().join("×"), f.unit))
        .collect();
    (!arrays.is_empty()).then(|| {
        format!(
            "the learner speaks protocol 1 (its hello answer has no \"protocol\": 2), but this task's percept holds arrays \
             ({}) that only protocol 2 carries: answer hello with \"protocol\": 2 (docs/PROTOCOL.md)",
            arrays.join(", ")
        )
    })
}

/// The float32 values of a base64 field (the inverse of [`encode_percept`]'s arrays), for
/// learners written in Rust and for tests.
pub fn decode_f32(text: &str) -> Result<Vec<f32>, String> {
    let bytes = base64::engine::general_purpose::STANDARD.decode(text).map_err(|e| format!("not base64: {e}"))?;
    if bytes.len() % 4 != 0 {
        return Err(format!("{} bytes is not a whole number of float32", bytes.len()));
    }
    Ok(bytes.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_come_from_suffixes_and_arrays_flatten_row_major() {
        let names: Vec<String> = ["h_mm", "theta_deg", "grip_force_n", "eps1"].iter().map(|s| s.to_string()).collect();
        let units: Vec<String> = scalar_fields(&names).into_iter().map(|f| f.unit).collect();
        assert_eq!(units, ["mm", "deg", "N", "1"]);
        let fields = [Field::scalar("a_mm", "mm"), Field::array("img", &[2, 3], "mm")];
        assert_eq!(values_len(&fields), 7);
        assert_eq!(flat_names(&fields), ["a_mm", "img[0,0]", "img[0,1]", "img[0,2]", "img[1,0]", "img[1,1]", "img[1,2]"]);
    }

    #[test]
    fn short_fields_are_numbers_and_long_ones_base64_float32() {
        let fields = [Field::scalar("h_mm", "mm"), Field::array("v", &[2], "1"), Field::array("img", &[4, 5], "mm")];
        let values: Vec<f64> = (0..23).map(|i| f64::from(i) * 0.5).collect();
        let json = encode_percept(&fields, &values);
        assert_eq!(json["h_mm"], json!(0.0));
        assert_eq!(json["v"], json!([0.5, 1.0]));
        let img = decode_f32(json["img"].as_str().unwrap()).unwrap();
        assert_eq!(img, (3..23).map(|i| i as f32 * 0.5).collect::<Vec<f32>>());
        assert_eq!(fields[2].spec_json()["dtype"], "float32");
        assert_eq!(fields[0].spec_json(), json!({"name":"h_mm","shape":[],"dtype":"float64","unit":"mm","encoding":"json"}));
        assert!(decode_f32("AAA").is_err());
    }
}
