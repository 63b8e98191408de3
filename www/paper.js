// What the paper reports for each of its six experiments (Tamassia et al. 2015, §4.2,
// Figures 2–7), by figure. The setups themselves (flavour, destination, sizes) are the
// core's: the `paper-setups` stage (src/experiment/paper.rs), which also documents how
// the labels [0], [45], [47] are read.
export const PAPER_CLAIMS = {
  2: 'A∪H and A∪L both converge, A∪H consistently better. A is worse at first but ends best. H performs very poorly (its options are far from the destination); L quite poorly too, with a slight advantage.',
  3: 'A∪L and L both outperform A∪H and A: in the wall world usually the only learned option is the destination itself. H performs very poorly.',
  4: 'H and A∪H are clearly best (the destination is one of the hallway options). A does well after exploring; A∪L converges slightly behind A; L is outperformed by all.',
  5: 'H and A∪H perform very well; L and A∪L also do well (the learned option is mostly the destination). A does well but takes longer.',
  6: 'A∪L, A∪H and A perform very well; H and L unexpectedly poorly.',
  7: 'A∪L and L about as in the pond world; A converges more quickly; A∪H better in general; H better than with ponds, but reaching the destination takes luck.',
};
