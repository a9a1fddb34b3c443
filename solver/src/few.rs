//! A list of at most `N` values on the stack (the solver allocates only its result).

#[derive(Clone, Copy, Debug)]
pub(crate) struct Few<T: Copy + Default, const N: usize> {
    pub(crate) items: [T; N],
    pub(crate) len: usize,
}

impl<T: Copy + Default, const N: usize> Default for Few<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy + Default, const N: usize> Few<T, N> {
    pub(crate) fn new() -> Self {
        Few { items: [T::default(); N], len: 0 }
    }
    pub(crate) fn from_slice(xs: &[T]) -> Self {
        let mut f = Self::new();
        xs.iter().for_each(|&x| f.push(x));
        f
    }
    pub(crate) fn push(&mut self, x: T) {
        // every use is sized for its worst case; a full list would drop a root
        debug_assert!(self.len < N, "Few<_, {N}> is full");
        if self.len < N {
            self.items[self.len] = x;
            self.len += 1;
        }
    }
    pub(crate) fn as_slice(&self) -> &[T] {
        &self.items[..self.len]
    }
}
