//! Values by name in a fixed order (coordinates, parameters): the typed
//! form of the `{NAME: value}` objects of the reports. Serialises as a map
//! in its own order; a non-finite number serialises as `null` (as JSON has
//! no NaN).

use serde::ser::{Serialize, SerializeMap, Serializer};

/// Name → value pairs in insertion order, each name once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Named<T> {
    entries: Vec<(String, T)>,
}

impl<T> Named<T> {
    /// No entries.
    pub fn new() -> Self {
        Named {
            entries: Vec::new(),
        }
    }

    /// Sets `name` to `value`: in place where the name is present, else last.
    pub fn insert(&mut self, name: impl Into<String>, value: T) {
        let name = name.into();
        match self.entries.iter_mut().find(|(n, _)| *n == name) {
            Some(entry) => entry.1 = value,
            None => self.entries.push((name, value)),
        }
    }

    /// Appends `name` without looking for it: the caller knows the names
    /// are distinct (coordinates).
    pub fn push_distinct(&mut self, name: impl Into<String>, value: T) {
        self.entries.push((name.into(), value));
    }

    /// Room for `additional` more entries.
    pub fn reserve(&mut self, additional: usize) {
        self.entries.reserve(additional);
    }

    /// The value of `name`, if present.
    pub fn get(&self, name: &str) -> Option<&T> {
        self.entries.iter().find(|(n, _)| n == name).map(|(_, v)| v)
    }

    /// The entries in order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &T)> {
        self.entries.iter().map(|(n, v)| (n.as_str(), v))
    }

    /// The values in order.
    pub fn values(&self) -> impl Iterator<Item = &T> {
        self.entries.iter().map(|(_, v)| v)
    }

    /// The number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True without entries.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

impl<T> FromIterator<(String, T)> for Named<T> {
    fn from_iter<I: IntoIterator<Item = (String, T)>>(iter: I) -> Self {
        let mut named = Named::new();
        for (name, value) in iter {
            named.insert(name, value);
        }
        named
    }
}

impl<T: Serialize> Serialize for Named<T> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.entries.len()))?;
        for (name, value) in &self.entries {
            map.serialize_entry(name, value)?;
        }
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_order_and_replaces_in_place() {
        let mut named: Named<f64> = [("x".to_string(), 1.0), ("a".to_string(), 2.0)]
            .into_iter()
            .collect();
        named.insert("x", 3.0);
        named.insert("b", f64::NAN);
        let names: Vec<&str> = named.iter().map(|(n, _)| n).collect();
        assert_eq!(names, ["x", "a", "b"]);
        assert_eq!(named.get("x"), Some(&3.0));
        assert_eq!(
            serde_json::to_string(&named).unwrap(),
            r#"{"x":3.0,"a":2.0,"b":null}"#
        );
    }
}
