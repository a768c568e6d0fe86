// Okabe & Ito's colour-blind-safe palette (Color Universal Design): the eight
// colours stay distinguishable under protanopia, deuteranopia and tritanopia.
// Each role also has its own shape, so colour is never the only cue.
export const palette = {
  head: 0x0072b2,        // blue; a sphere with a nose pointing forward
  wrist: 0x009e73,       // bluish green; a cube
  fingertip: 0xd55e00,   // vermillion; a small sphere
  target: 0xe69f00,      // orange; an octahedron (the user's wireframe)
  ray: 0xcc79a7,         // reddish purple; a thin rod from the head through the fingertip
  skeleton: 0x56b4e9,    // sky blue; bones and joints of the avatar's upper body
  object: 0x666666,      // grey; the room's objects (a box)
  background: 0xf2f2f2,
  grid: 0xbbbbbb,
};
export const css = (c) => `#${c.toString(16).padStart(6, '0')}`;
