//! A vector of at most `N` small `Copy` values stored inline: task states are cloned at
//! every planner step, and two heap vectors per clone cost more than the step itself.

use std::fmt;
use std::hash::{Hash, Hasher};
use std::ops::{Deref, DerefMut};

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// Up to `N` values inline; behaves as a slice. Serialised as a plain sequence.
#[derive(Clone, Copy)]
pub struct InlineVec<T: Copy + Default, const N: usize> {
    len: u8,
    items: [T; N],
}

impl<T: Copy + Default, const N: usize> InlineVec<T, N> {
    /// Longest vector this type holds (`N`, capped at 255).
    pub const CAPACITY: usize = if N < 255 { N } else { 255 };

    pub fn new() -> Self {
        Self {
            len: 0,
            items: [T::default(); N],
        }
    }

    /// The values of `s`, or `None` if there are more than [`Self::CAPACITY`].
    pub fn from_slice(s: &[T]) -> Option<Self> {
        (s.len() <= Self::CAPACITY).then(|| {
            let mut v = Self::new();
            v.items[..s.len()].copy_from_slice(s);
            v.len = s.len() as u8;
            v
        })
    }

    /// Appends `value`; returns false (and drops it) when full.
    pub fn push(&mut self, value: T) -> bool {
        if (self.len as usize) < Self::CAPACITY {
            self.items[self.len as usize] = value;
            self.len += 1;
            true
        } else {
            false
        }
    }
}

impl<T: Copy + Default, const N: usize> Default for InlineVec<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy + Default, const N: usize> Deref for InlineVec<T, N> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.items[..self.len as usize]
    }
}

impl<T: Copy + Default, const N: usize> DerefMut for InlineVec<T, N> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.items[..self.len as usize]
    }
}

/// Hazard: values beyond [`InlineVec::CAPACITY`] are dropped. Task states are built from a
/// validated [`TaskSpec`](super::TaskSpec), which never has more items or kinds than fit.
impl<T: Copy + Default, const N: usize> FromIterator<T> for InlineVec<T, N> {
    fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
        let mut v = Self::new();
        for x in iter {
            if !v.push(x) {
                break;
            }
        }
        v
    }
}

impl<'a, T: Copy + Default, const N: usize> IntoIterator for &'a InlineVec<T, N> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<'a, T: Copy + Default, const N: usize> IntoIterator for &'a mut InlineVec<T, N> {
    type Item = &'a mut T;
    type IntoIter = std::slice::IterMut<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter_mut()
    }
}

impl<T: Copy + Default + PartialEq, const N: usize> PartialEq for InlineVec<T, N> {
    fn eq(&self, other: &Self) -> bool {
        **self == **other
    }
}

impl<T: Copy + Default + Eq, const N: usize> Eq for InlineVec<T, N> {}

impl<T: Copy + Default + Hash, const N: usize> Hash for InlineVec<T, N> {
    fn hash<H: Hasher>(&self, state: &mut H) {
        (**self).hash(state)
    }
}

impl<T: Copy + Default + fmt::Debug, const N: usize> fmt::Debug for InlineVec<T, N> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_list().entries(self.iter()).finish()
    }
}

impl<T: Copy + Default + Serialize, const N: usize> Serialize for InlineVec<T, N> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        (**self).serialize(serializer)
    }
}

impl<'de, T: Copy + Default + Deserialize<'de>, const N: usize> Deserialize<'de>
    for InlineVec<T, N>
{
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let v: Vec<T> = Vec::deserialize(deserializer)?;
        Self::from_slice(&v).ok_or_else(|| {
            serde::de::Error::custom(format!(
                "{} values where at most {} fit",
                v.len(),
                Self::CAPACITY
            ))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn behaves_as_its_slice_and_refuses_overflow() {
        let mut v: InlineVec<u8, 3> = [1, 2].into_iter().collect();
        assert_eq!(&*v, &[1, 2]);
        assert!(v.push(3));
        assert!(!v.push(4));
        assert_eq!(v.len(), 3);
        assert!(InlineVec::<u8, 3>::from_slice(&[1, 2, 3, 4]).is_none());
        let w: InlineVec<u8, 3> = [1, 2, 3, 9].into_iter().collect();
        assert_eq!(v, w, "collect stops at capacity");
        assert_eq!(serde_json::to_string(&v).ok().as_deref(), Some("[1,2,3]"));
        let back: Result<InlineVec<u8, 3>, _> = serde_json::from_str("[1,2,3,4]");
        assert!(back.is_err());
    }
}
