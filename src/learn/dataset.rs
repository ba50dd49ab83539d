//! Exemplars stored column-wise, with every attribute kept in sorted order so that the
//! tree builder never sorts: inserting one exemplar costs O(n) per attribute, rebuilding a
//! tree costs O(k·n) per level instead of O(k·n·log n).

use crate::error::{Error, Result};

/// A growing set of labelled rows over named real attributes.
#[derive(Debug, Clone, PartialEq)]
pub struct Dataset {
    names: Vec<String>,
    columns: Vec<Vec<f64>>,
    labels: Vec<bool>,
    /// Per attribute, row indices sorted by (value, row index).
    orders: Vec<Vec<u32>>,
}

impl Dataset {
    /// An empty dataset over the named attributes.
    pub fn new(names: Vec<String>) -> Self {
        let k = names.len();
        Dataset { names, columns: vec![Vec::new(); k], labels: Vec::new(), orders: vec![Vec::new(); k] }
    }

    /// Adds one row. Rejects rows of the wrong width and non-finite values, which would
    /// make thresholds meaningless.
    pub fn push(&mut self, row: &[f64], label: bool) -> Result<()> {
        if row.len() != self.names.len() {
            return Err(Error::InvalidParam {
                name: "row".into(),
                value: format!("{} values", row.len()),
                expected: format!("{} values ({})", self.names.len(), self.names.join(", ")),
            });
        }
        if let Some((i, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Error::InvalidParam { name: self.names[i].clone(), value: v.to_string(), expected: "a finite number".into() });
        }
        let index = u32::try_from(self.labels.len()).map_err(|_| Error::InvalidParam {
            name: "rows".into(),
            value: self.labels.len().to_string(),
            expected: "fewer than 2^32 rows".into(),
        })?;
        for (a, &v) in row.iter().enumerate() {
            let column = &self.columns[a];
            // The new row has the largest index, so it goes after every equal value.
            let at = self.orders[a].partition_point(|&j| column[j as usize] <= v);
            self.orders[a].insert(at, index);
            self.columns[a].push(v);
        }
        self.labels.push(label);
        Ok(())
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.labels.len()
    }

    /// `true` when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.labels.is_empty()
    }

    /// Number of attributes.
    pub fn n_attributes(&self) -> usize {
        self.names.len()
    }

    /// Attribute names.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// The values of attribute `a`, in row order.
    pub fn column(&self, a: usize) -> &[f64] {
        &self.columns[a]
    }

    /// Row labels (`true` = success).
    pub fn labels(&self) -> &[bool] {
        &self.labels
    }

    /// Row indices of attribute `a` sorted by (value, row index).
    pub fn order(&self, a: usize) -> &[u32] {
        &self.orders[a]
    }

    /// Row `i` as a vector of attribute values.
    pub fn row(&self, i: usize) -> Vec<f64> {
        self.columns.iter().map(|c| c[i]).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_sorted_orders_with_stable_ties() {
        let mut d = Dataset::new(vec!["x".into(), "y".into()]);
        for (x, y) in [(3.0, 1.0), (1.0, 1.0), (2.0, 0.0), (1.0, 5.0)] {
            d.push(&[x, y], true).unwrap();
        }
        assert_eq!(d.order(0), &[1, 3, 2, 0]);
        assert_eq!(d.order(1), &[2, 0, 1, 3]);
    }

    #[test]
    fn rejects_nan_and_wrong_width() {
        let mut d = Dataset::new(vec!["x".into()]);
        assert!(d.push(&[f64::NAN], true).is_err());
        assert!(d.push(&[1.0, 2.0], true).is_err());
        assert!(d.is_empty());
    }
}
