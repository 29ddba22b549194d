//! Lists of items per key (a deck map's grid cell, a route graph's node) in one array:
//! key k's are `items[start[k]..start[k + 1]]`. A `Vec` a key was an allocation a key,
//! hundreds of thousands on the built-in ship, scattered over the heap where every step
//! looks them up.

/// Items grouped by key, each key's in the order they were given.
#[derive(Clone, Debug, Default)]
pub(crate) struct KeyedLists<T> {
    start: Vec<u32>,
    items: Vec<T>,
}

impl<T: Copy + Default> KeyedLists<T> {
    /// Group `(key, item)` pairs with keys below `keys` by a counting sort: stable, so
    /// each key's items keep the order of `pairs`.
    pub(crate) fn from_pairs(keys: usize, pairs: impl Iterator<Item = (u32, T)> + Clone) -> Self {
        let mut start = vec![0u32; keys + 1];
        for (k, _) in pairs.clone() {
            start[k as usize + 1] += 1;
        }
        for k in 0..keys {
            start[k + 1] += start[k];
        }
        let mut next = start.clone();
        let mut items = vec![T::default(); start[keys] as usize];
        for (k, item) in pairs {
            let slot = &mut next[k as usize];
            items[*slot as usize] = item;
            *slot += 1;
        }
        KeyedLists { start, items }
    }

    #[inline]
    pub(crate) fn get(&self, key: usize) -> &[T] {
        &self.items[self.start[key] as usize..self.start[key + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn each_key_holds_its_items_in_the_order_given() {
        let pairs = [(2, 'a'), (0, 'b'), (2, 'c'), (3, 'd'), (0, 'e')];
        let l = KeyedLists::from_pairs(5, pairs.iter().copied());
        assert_eq!(l.get(0), ['b', 'e']);
        assert!(l.get(1).is_empty());
        assert_eq!(l.get(2), ['a', 'c']);
        assert_eq!(l.get(3), ['d']);
        assert!(l.get(4).is_empty());
    }
}
