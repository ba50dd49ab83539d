//! A mesh's scale: the factors its file coordinates are multiplied by along x, y and z before
//! they are read in its units, as URDF's `<mesh scale="0.015 0.015 0.015">` (anisotropic in
//! some object sets). One factor stands for all three: `--scale 50` and `scale = 50` in a
//! sidecar as before, `--scale 1,1,2` and `scale = [1.0, 1.0, 2.0]` per axis.

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use std::fmt;
use std::str::FromStr;

/// Largest factor accepted, and the inverse of the smallest.
pub const MAX_SCALE: f64 = 1e6;

/// The factors along x, y, z.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Scale(pub [f64; 3]);

impl Scale {
    /// No scaling.
    pub const ONE: Scale = Scale([1.0; 3]);

    /// The same factor along every axis.
    pub fn uniform(factor: f64) -> Scale {
        Scale([factor; 3])
    }

    /// Whether every axis has the same factor (the same bits: one NaN given once is uniform).
    pub fn is_uniform(&self) -> bool {
        let bits = self.0.map(f64::to_bits);
        bits[1] == bits[0] && bits[2] == bits[0]
    }

    /// Whether this is no scaling at all.
    pub fn is_one(&self) -> bool {
        *self == Scale::ONE
    }

    /// The largest factor.
    pub fn largest(&self) -> f64 {
        self.0.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    }

    /// Every factor times `k`.
    pub fn times(&self, k: f64) -> Scale {
        Scale(self.0.map(|s| s * k))
    }

    /// Refuses factors that cannot be meant: not finite, not positive, or beyond a factor of a
    /// million either way; the message names the axis when they differ.
    pub fn check(&self) -> Result<(), String> {
        if self.is_uniform() {
            return check_factor(self.0[0]);
        }
        for (axis, s) in ["x", "y", "z"].iter().zip(self.0) {
            check_factor(s).map_err(|e| format!("{axis}: {e}"))?;
        }
        Ok(())
    }
}

/// Refuses one factor that cannot be meant (see [`Scale::check`]).
pub fn check_factor(scale: f64) -> Result<(), String> {
    if scale.is_finite() && (1.0 / MAX_SCALE..=MAX_SCALE).contains(&scale) {
        Ok(())
    } else {
        Err(format!("scale {scale}: expected a positive factor from {} to {MAX_SCALE}", 1.0 / MAX_SCALE))
    }
}

impl FromStr for Scale {
    type Err = String;

    /// `S` or `X,Y,Z` (the command line's form), each a factor [`Scale::check`] accepts.
    fn from_str(s: &str) -> Result<Scale, String> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        let numbers = parts
            .iter()
            .map(|p| p.parse::<f64>().map_err(|_| format!("'{s}': '{p}' is not a number")))
            .collect::<Result<Vec<f64>, String>>()?;
        let scale = match numbers[..] {
            [f] => Scale::uniform(f),
            [x, y, z] => Scale([x, y, z]),
            _ => return Err(format!("'{s}': expected one factor (S) or three (X,Y,Z), got {}", numbers.len())),
        };
        scale.check().map_err(|e| format!("'{s}': {e}"))?;
        Ok(scale)
    }
}

impl fmt::Display for Scale {
    /// `S` when uniform, else `X,Y,Z` (what `--scale` takes).
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.is_uniform() {
            write!(f, "{}", self.0[0])
        } else {
            write!(f, "{},{},{}", self.0[0], self.0[1], self.0[2])
        }
    }
}

/// The sidecar's form: a number when uniform (as every sidecar before per-axis scales), else
/// an array of three.
#[derive(Serialize, Deserialize)]
#[serde(untagged)]
enum Written {
    One(f64),
    PerAxis([f64; 3]),
}

impl Serialize for Scale {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.is_uniform() {
            Written::One(self.0[0]).serialize(s)
        } else {
            Written::PerAxis(self.0).serialize(s)
        }
    }
}

impl<'de> Deserialize<'de> for Scale {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Scale, D::Error> {
        match Written::deserialize(d).map_err(|_| serde::de::Error::custom("expected a factor or an array of three [x, y, z]"))? {
            Written::One(f) => Ok(Scale::uniform(f)),
            Written::PerAxis(a) => Ok(Scale(a)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_factor_or_three_and_nothing_else() {
        assert_eq!("50".parse::<Scale>(), Ok(Scale::uniform(50.0)));
        assert_eq!("0.015, 0.015,0.03".parse::<Scale>(), Ok(Scale([0.015, 0.015, 0.03])));
        assert_eq!("1,2".parse::<Scale>().unwrap_err(), "'1,2': expected one factor (S) or three (X,Y,Z), got 2");
        assert_eq!("0,1,1".parse::<Scale>().unwrap_err(), "'0,1,1': x: scale 0: expected a positive factor from 0.000001 to 1000000");
        assert_eq!("1,a,1".parse::<Scale>().unwrap_err(), "'1,a,1': 'a' is not a number");
        assert_eq!("nan".parse::<Scale>().unwrap_err(), "'nan': scale NaN: expected a positive factor from 0.000001 to 1000000");
        assert_eq!((Scale([1.0, 2.0, 3.0]).to_string(), Scale::uniform(2.5).to_string()), ("1,2,3".to_string(), "2.5".to_string()));
    }

    #[test]
    fn a_uniform_scale_is_written_as_one_number() {
        #[derive(Serialize, Deserialize, PartialEq, Debug)]
        struct S {
            scale: Scale,
        }
        assert_eq!(toml::to_string(&S { scale: Scale::uniform(0.05) }).unwrap().trim(), "scale = 0.05");
        assert_eq!(toml::to_string(&S { scale: Scale([1.0, 1.0, 2.0]) }).unwrap().trim(), "scale = [1.0, 1.0, 2.0]");
        assert_eq!(toml::from_str::<S>("scale = 3").unwrap().scale, Scale::uniform(3.0));
        assert_eq!(toml::from_str::<S>("scale = [1, 2, 3]").unwrap().scale, Scale([1.0, 2.0, 3.0]));
        assert!(toml::from_str::<S>("scale = [1, 2]").unwrap_err().to_string().contains("an array of three"));
    }
}
