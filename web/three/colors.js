// Rig colours, shared by the 3D models and the 2D dashboard (no three.js here): a rig's kit
// colour comes from its id's group ("home-7" -> "home"), so one team has one colour everywhere,
// and its number shifts the lightness a little so team mates stay apart.

// Kit colours that stand out on a green pitch and from each other.
export const TEAM_COLORS = [0xd62828, 0x1d4ed8, 0xf4c430, 0xf2f2f2, 0xf77f00, 0x7b2cbf, 0x00a6c8, 0x2b2d42];

/** The group of an id ("home-7" -> "home", "ball" -> "ball") and its number (7, or null). */
export function idGroup(id) {
  const m = /^(.*?)[-_ ]?(\d*)$/.exec(String(id));
  return { group: m[1] || String(id), number: m[2] ? Number(m[2]) : null };
}

/** The kit colour (0xRRGGBB) of a group: a hash of its name into TEAM_COLORS. */
export function groupColor(group) {
  let h = 2166136261;
  for (let i = 0; i < group.length; i++) h = Math.imul(h ^ group.charCodeAt(i), 16777619);
  return TEAM_COLORS[(h >>> 0) % TEAM_COLORS.length];
}

/** A lightness step in [-2, 2] for a rig number, so team mates differ slightly. */
export function numberShade(number) {
  return number === null ? -2 : (number % 5) - 2;
}

/** The CSS colour of a group ("#rrggbb"). */
export function cssColor(hex) {
  return `#${hex.toString(16).padStart(6, '0')}`;
}
