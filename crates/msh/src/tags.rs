//! Lists of MSH tags.

use std::collections::HashSet;

/// A list of MSH tags in order: a data block's entries, or a state file's nodes and elements.
/// The stages number nodes and elements consecutively, so a run `first, first + 1, ...` is
/// kept as its first tag and length (16 bytes in all, not 8 per entry: on a model file of
/// 1.66e6 elements its five element fields held 66 MB of tags as vectors). Any other
/// sequence is a vector. Equality compares the sequences, whatever their form.
#[derive(Debug, Clone)]
pub struct DataTags {
    repr: Repr,
}

#[derive(Debug, Clone)]
enum Repr {
    /// Entry `i` has tag `first + i`.
    Run {
        first: usize,
        len: usize,
    },
    List(Vec<usize>),
}

impl Default for DataTags {
    fn default() -> Self {
        DataTags { repr: Repr::Run { first: 0, len: 0 } }
    }
}

impl DataTags {
    /// No tags.
    pub fn new() -> Self {
        Self::default()
    }

    /// Appends `tag`; a run stays a run while each tag follows the last.
    pub fn push(&mut self, tag: usize) {
        match &mut self.repr {
            Repr::Run { first, len } if *len == 0 => {
                *first = tag;
                *len = 1;
            }
            Repr::Run { first, len } if first.checked_add(*len) == Some(tag) => *len += 1,
            Repr::Run { first, len } => {
                let mut list: Vec<usize> = (*first..*first + *len).collect();
                list.push(tag);
                self.repr = Repr::List(list);
            }
            Repr::List(list) => list.push(tag),
        }
    }

    /// Room for `additional` more tags, where they are held as a vector.
    pub fn reserve(&mut self, additional: usize) {
        if let Repr::List(list) = &mut self.repr {
            list.reserve(additional);
        }
    }

    /// Number of tags.
    pub fn len(&self) -> usize {
        match &self.repr {
            Repr::Run { len, .. } => *len,
            Repr::List(list) => list.len(),
        }
    }

    /// Whether there is no tag.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The tag of entry `i`, if there is one.
    pub fn get(&self, i: usize) -> Option<usize> {
        match &self.repr {
            Repr::Run { first, len } => (i < *len).then(|| first + i),
            Repr::List(list) => list.get(i).copied(),
        }
    }

    /// The tag of entry `i`; panics past the end, as indexing a vector does.
    pub fn at(&self, i: usize) -> usize {
        self.get(i).unwrap_or_else(|| panic!("tag {i} of {}", self.len()))
    }

    /// The tags in entry order.
    pub fn iter(&self) -> impl Iterator<Item = usize> + Clone + '_ {
        let (run, list) = match &self.repr {
            Repr::Run { first, len } => (*first..*first + *len, &[][..]),
            Repr::List(list) => (0..0, &list[..]),
        };
        run.chain(list.iter().copied())
    }

    /// Whether some entry has tag `tag`.
    pub fn contains(&self, tag: usize) -> bool {
        match &self.repr {
            Repr::Run { first, len } => tag.checked_sub(*first).is_some_and(|i| i < *len),
            Repr::List(list) => list.contains(&tag),
        }
    }

    /// A membership test for many lookups: a range check for a run, a hash set otherwise.
    pub fn membership(&self) -> impl Fn(usize) -> bool + '_ {
        let set: Option<HashSet<usize>> = match &self.repr {
            Repr::Run { .. } => None,
            Repr::List(list) => Some(list.iter().copied().collect()),
        };
        move |t| match (&self.repr, &set) {
            (Repr::Run { .. }, _) => self.contains(t),
            (_, Some(set)) => set.contains(&t),
            _ => false,
        }
    }

    /// Keeps the first `len` tags.
    pub fn truncate(&mut self, len: usize) {
        match &mut self.repr {
            Repr::Run { len: n, .. } => *n = len.min(*n),
            Repr::List(list) => list.truncate(len),
        }
    }

    /// Removes every tag, keeping a vector's allocation.
    pub fn clear(&mut self) {
        match &mut self.repr {
            Repr::Run { len, .. } => *len = 0,
            Repr::List(list) => list.clear(),
        }
    }

    /// The tags as a vector.
    pub fn to_vec(&self) -> Vec<usize> {
        self.iter().collect()
    }
}

impl PartialEq for DataTags {
    fn eq(&self, other: &Self) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter())
    }
}
impl Eq for DataTags {}

impl PartialEq<[usize]> for DataTags {
    fn eq(&self, other: &[usize]) -> bool {
        self.len() == other.len() && self.iter().eq(other.iter().copied())
    }
}
impl PartialEq<Vec<usize>> for DataTags {
    fn eq(&self, other: &Vec<usize>) -> bool {
        *self == other[..]
    }
}

impl FromIterator<usize> for DataTags {
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Self {
        let mut tags = DataTags::new();
        for t in iter {
            tags.push(t);
        }
        tags
    }
}

impl From<Vec<usize>> for DataTags {
    fn from(list: Vec<usize>) -> Self {
        list.into_iter().collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_stays_a_run_and_a_break_makes_a_list() {
        let mut t = DataTags::new();
        for k in 5..9 {
            t.push(k);
        }
        assert!(matches!(t.repr, Repr::Run { first: 5, len: 4 }));
        assert_eq!(t.iter().count(), 4);
        assert!(t.contains(8) && !t.contains(9) && !t.contains(4));
        t.push(3);
        assert!(matches!(t.repr, Repr::List(_)));
        assert_eq!(t, vec![5, 6, 7, 8, 3]);
        assert_eq!((t.get(4), t.get(5), t.len()), (Some(3), None, 5));
        let run: DataTags = (1..4).collect();
        assert_eq!(run, DataTags::from(vec![1, 2, 3]), "equal whatever the form");
        assert_ne!(run, DataTags::from(vec![1, 2]));
        let mut short = run.clone();
        short.truncate(2);
        assert_eq!(short, vec![1, 2]);
        let mut cleared = run.clone();
        cleared.clear();
        cleared.push(7);
        assert_eq!(cleared, vec![7]);
    }

    /// A consecutive run is kept as its ends and reads back as the list; a list that breaks
    /// the run anywhere is kept as it is, with the same reads; membership agrees with the list.
    #[test]
    fn tags_read_back_as_their_list() {
        let lists: [Vec<usize>; 5] = [vec![], vec![7], (1..=1000).collect(), vec![5, 6, 7, 9, 10], vec![3, 2, 1]];
        for list in lists {
            let tags: DataTags = list.iter().copied().collect();
            assert_eq!(tags.len(), list.len());
            assert_eq!(tags.is_empty(), list.is_empty());
            assert_eq!(tags.iter().collect::<Vec<_>>(), list);
            for (i, &t) in list.iter().enumerate() {
                assert_eq!(tags.at(i), t);
            }
            let member = tags.membership();
            for t in 0..1010 {
                assert_eq!(member(t), list.contains(&t), "{t} in {list:?}");
            }
            let run = list.windows(2).all(|w| w[1] == w[0] + 1);
            assert_eq!(matches!(tags.repr, Repr::Run { .. }), run, "{list:?}");
        }
    }

    #[test]
    #[should_panic(expected = "tag 3 of 3")]
    fn a_tag_past_the_end_is_refused() {
        let tags: DataTags = [4, 5, 6].into_iter().collect();
        tags.at(3);
    }
}
