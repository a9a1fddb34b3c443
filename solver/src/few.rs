//! A list of at most `N` values on the stack (the solver allocates only its result).

#[derive(Clone, Copy, Debug)]
pub(crate) struct Few<T: Copy + Default, const N: usize> {
    pub(crate) items: [T; N],
    pub(crate) len: usize,
    /// A [`Few::try_push`] found the list full and dropped its value.
    pub(crate) lost: bool,
}

impl<T: Copy + Default, const N: usize> Default for Few<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Copy + Default, const N: usize> Few<T, N> {
    pub(crate) fn new() -> Self {
        Few { items: [T::default(); N], len: 0, lost: false }
    }
    pub(crate) fn from_slice(xs: &[T]) -> Self {
        let mut f = Self::new();
        xs.iter().for_each(|&x| f.push(x));
        f
    }
    pub(crate) fn push(&mut self, x: T) {
        // every use is sized for its worst case; a full list would drop a root
        debug_assert!(self.len < N, "Few<_, {N}> is full");
        self.try_push(x);
    }
    /// [`Few::push`] where the worst case exceeds `N` (the knots of a root
    /// isolation, whose near-double critical points may multiply with each
    /// derivative): a full list records the loss in `lost`, for the caller to
    /// withdraw its certificate.
    pub(crate) fn try_push(&mut self, x: T) {
        if self.len < N {
            self.items[self.len] = x;
            self.len += 1;
        } else {
            self.lost = true;
        }
    }
    pub(crate) fn as_slice(&self) -> &[T] {
        &self.items[..self.len]
    }
}
