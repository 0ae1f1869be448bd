// File-system guards shared by the server's routes: what may be served, what is a manifest.
import fsp from 'node:fs/promises';
import path from 'node:path';

/** Is this file a manifest (by name: manifest.json or *.manifest.json)? */
export function isManifestName(file) {
  const base = path.basename(file);
  return base === 'manifest.json' || base.endsWith('.manifest.json');
}

/** The real path of `file` (symlinks resolved) when it lies inside the real path of `dir`,
 *  else null (also when either does not exist). */
export async function realInside(file, dir) {
  let real, realDir;
  try {
    [real, realDir] = await Promise.all([fsp.realpath(file), fsp.realpath(dir)]);
  } catch {
    return null;
  }
  return real === realDir || real.startsWith(realDir + path.sep) ? real : null;
}

/** Does any segment of a normalised URL path start with a dot (dotfiles, `..`)? */
export function hasDotSegment(urlPath) {
  return urlPath.split('/').some((part) => part.startsWith('.'));
}
