//! A plan file's map that remembers the keys written more than once.
//!
//! RON reads a map with a key written twice as the map with the last value,
//! silently, so a plan whose `params` sets `"shoot_within"` twice means the
//! second without a word. [`Keyed`] reads the same map and keeps the list of
//! repeated keys, so `crab check` can warn where the file repeats itself.

use std::hash::Hash;
use std::ops::{Deref, DerefMut};

use indexmap::IndexMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// An ordered map, as written, and the keys that were written again.
#[derive(Debug, Clone)]
pub struct Keyed<K, V> {
    map: IndexMap<K, V>,
    repeated: Vec<K>,
}

impl<K, V> Keyed<K, V> {
    /// Keys written more than once, in the order their repeats came.
    pub fn repeated(&self) -> &[K] {
        &self.repeated
    }
}

impl<K, V> Default for Keyed<K, V> {
    fn default() -> Keyed<K, V> {
        Keyed {
            map: IndexMap::new(),
            repeated: Vec::new(),
        }
    }
}

impl<K: Hash + Eq, V: PartialEq> PartialEq for Keyed<K, V> {
    /// Two maps are equal when they map the same keys to the same values;
    /// how the files were written does not matter.
    fn eq(&self, other: &Keyed<K, V>) -> bool {
        self.map == other.map
    }
}

impl<K, V> Deref for Keyed<K, V> {
    type Target = IndexMap<K, V>;

    fn deref(&self) -> &IndexMap<K, V> {
        &self.map
    }
}

impl<K, V> DerefMut for Keyed<K, V> {
    fn deref_mut(&mut self) -> &mut IndexMap<K, V> {
        &mut self.map
    }
}

impl<K, V> From<IndexMap<K, V>> for Keyed<K, V> {
    fn from(map: IndexMap<K, V>) -> Keyed<K, V> {
        Keyed {
            map,
            repeated: Vec::new(),
        }
    }
}

impl<K: Hash + Eq, V> FromIterator<(K, V)> for Keyed<K, V> {
    fn from_iter<I: IntoIterator<Item = (K, V)>>(iter: I) -> Keyed<K, V> {
        Keyed::from(iter.into_iter().collect::<IndexMap<K, V>>())
    }
}

impl<'a, K, V> IntoIterator for &'a Keyed<K, V> {
    type Item = (&'a K, &'a V);
    type IntoIter = indexmap::map::Iter<'a, K, V>;

    fn into_iter(self) -> Self::IntoIter {
        self.map.iter()
    }
}

impl<K: Serialize + Hash + Eq, V: Serialize> Serialize for Keyed<K, V> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        self.map.serialize(s)
    }
}

impl<'de, K, V> Deserialize<'de> for Keyed<K, V>
where
    K: Deserialize<'de> + Hash + Eq + Clone,
    V: Deserialize<'de>,
{
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Keyed<K, V>, D::Error> {
        struct Visit<K, V>(std::marker::PhantomData<(K, V)>);

        impl<'de, K, V> serde::de::Visitor<'de> for Visit<K, V>
        where
            K: Deserialize<'de> + Hash + Eq + Clone,
            V: Deserialize<'de>,
        {
            type Value = Keyed<K, V>;

            fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                f.write_str("a map")
            }

            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                mut access: A,
            ) -> Result<Keyed<K, V>, A::Error> {
                let mut out = Keyed::default();
                while let Some((k, v)) = access.next_entry::<K, V>()? {
                    if out.map.contains_key(&k) {
                        out.repeated.push(k.clone());
                    }
                    // As RON would: the last one written counts.
                    out.map.insert(k, v);
                }
                Ok(out)
            }
        }

        d.deserialize_map(Visit(std::marker::PhantomData))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_repeated_key_is_remembered_and_the_last_value_counts() {
        let m: Keyed<String, i32> = ron::from_str(r#"{"a": 1, "b": 2, "a": 3}"#).unwrap();
        assert_eq!(m.repeated(), ["a".to_string()]);
        assert_eq!(m["a"], 3);
        assert_eq!(m.keys().collect::<Vec<_>>(), ["a", "b"]);
        let clean: Keyed<String, i32> = ron::from_str(r#"{"a": 1, "b": 3}"#).unwrap();
        assert!(clean.repeated().is_empty());
        let same: Keyed<String, i32> = ron::from_str(r#"{"a": 3, "b": 2}"#).unwrap();
        assert_eq!(m, same, "equal whatever was repeated");
        assert_eq!(ron::to_string(&same).unwrap(), r#"{"a":3,"b":2}"#);
    }
}
