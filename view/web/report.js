// report.js - the script of a `transeg report` page: click a table heading to sort its rows
// (numbers by value, missing values last; text alphabetically), and the page's state in
// #status (data-status="ok" once the charts are in place, "error: ..." otherwise), which the
// browser tests read. A classic script: it runs from file:// pages without any import.
(function () {
    var status = document.getElementById('status');
    function fail(message) {
        status.dataset.status = 'error: ' + message;
        status.textContent = 'error: ' + message;
    }
    window.addEventListener('error', function (e) { fail(String(e.message)); });
    function key(cell) {
        var v = cell.getAttribute('data-v');
        if (v === null) return { text: cell.textContent.trim() };
        return { number: v === '' ? NaN : parseFloat(v) };
    }
    function compare(a, b) {
        if (a.text !== undefined || b.text !== undefined)
            return String(a.text || '').localeCompare(String(b.text || ''), undefined,
                                                      { numeric: true });
        var an = isNaN(a.number), bn = isNaN(b.number);
        if (an || bn) return an - bn;
        return a.number - b.number;
    }
    document.querySelectorAll('table.sortable').forEach(function (table) {
        var heads = table.querySelectorAll('thead th');
        heads.forEach(function (th, column) {
            th.addEventListener('click', function () {
                var descending = th.classList.contains('asc');
                heads.forEach(function (h) { h.classList.remove('asc', 'desc'); });
                th.classList.add(descending ? 'desc' : 'asc');
                var body = table.tBodies[0];
                var rows = Array.prototype.slice.call(body.rows);
                rows.sort(function (r, s) {
                    var c = compare(key(r.cells[column]), key(s.cells[column]));
                    return descending ? -c : c;
                });
                rows.forEach(function (r) { body.appendChild(r); });
            });
        });
    });
    var charts = document.querySelectorAll('figure.chart-fig svg').length;
    var expected = parseInt(status.getAttribute('data-charts'), 10);
    if (charts !== expected) fail(charts + ' charts drawn, ' + expected + ' written');
    else if (!status.dataset.status.startsWith('error'))
        status.dataset.status = 'ok';
    status.textContent = charts + ' charts; click a table heading to sort by it';
})();
