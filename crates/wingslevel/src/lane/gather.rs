//! Structs whose fields are lanes, moved between one aircraft's values (`S<f64>`) and a
//! group's lanes (`S<F4>`): [`lanes_of!`] writes the moves for a struct's field list.

/// `gather`, `lane` and `set_lane` for a struct `$name<L>` whose fields are all `L`
/// (`$field`) or structs of lanes themselves (`$nested: Type`, given the same methods by
/// this macro):
///
/// - `gather(one)`: lane `l` of every field from `one(l)` (an `&$name<f64>`, e.g. one
///   aircraft's);
/// - `lane(l)`: the `$name<f64>` of lane `l`;
/// - `set_lane(l, v)`: lane `l` of every field from `v`, the other lanes kept.
///
/// Moves only: every lane keeps the bits it was given.
macro_rules! lanes_of {
    ($name:ident { $($field:ident),* $(,)? } $(nested { $($nested:ident: $nty:ident),* $(,)? })?) => {
        #[allow(dead_code)] // not every struct uses every move
        impl<L: $crate::lane::Lane> $name<L> {
            /// Lane `l` of every field from `one(l)`.
            #[inline(always)]
            pub(crate) fn gather<'a>(one: impl Fn(usize) -> &'a $name<f64>) -> Self {
                $name {
                    $($field: L::from_fn(|l| one(l).$field),)*
                    $($($nested: $nty::<L>::gather(|l| &one(l).$nested),)*)?
                }
            }

            /// The values of lane `l`.
            #[inline(always)]
            pub(crate) fn lane(&self, l: usize) -> $name<f64> {
                $name {
                    $($field: self.$field.lane(l),)*
                    $($($nested: self.$nested.lane(l),)*)?
                }
            }

            /// Lane `l` of every field set from `v`, the other lanes kept.
            #[inline(always)]
            pub(crate) fn set_lane(&mut self, l: usize, v: &$name<f64>) {
                $(self.$field.put(l, v.$field);)*
                $($(self.$nested.set_lane(l, &v.$nested);)*)?
            }
        }
    };
}
pub(crate) use lanes_of;
