// A load error that names the file, the line and the column where the input
// went wrong, so the page can say exactly what to fix.
export class InputError extends Error {
  constructor(file, where, message) {
    super(`${file}${where ? ', ' + where : ''}: ${message}`);
    this.name = 'InputError';
    this.file = file;
    this.where = where;
  }
}
