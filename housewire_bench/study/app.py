"""The study's web app (Starlette, served by uvicorn): the participant's page,
the pictures and 3D pages of the houses, and the JSON API.

========================  ====================================================
``GET /``                 the participant's page (:mod:`.page`)
``GET /houses/STEM.png``  a house's picture; ``.html``: its 3D page
``GET /api/next``         ``?participant=ID``: the next pair, or ``finished``
``POST /api/choice``      ``{"participant", "pair", "choice"}``: one choice
========================  ====================================================

Answers: 400 for an invalid participant id or a malformed body, 404 for an
unknown participant or pair, 409 for a second choice of the same pair, 403
for any request without the token when the study has one; never 500 for
anything a client sends. Handlers run on the event loop, one at a time, over
one SQLite connection: choices are serialized without locks, and each is
committed (WAL, ``synchronous=FULL``) before it is answered.
"""

from __future__ import annotations

import contextlib
import hmac
import json
import os
import re
import sqlite3
from http.cookies import SimpleCookie
from pathlib import Path
from urllib.parse import parse_qs

from .database import HOUSES_DIR, Outcome, StudyDatabase
from .design import valid_participant
from .page import participant_page

__all__ = ["TOKEN_COOKIE", "TOKEN_HEADER", "create_app", "serve_study"]

#: Where a request may carry the token: ``?token=``, this header, ``Authorization: Bearer``, or this cookie.
TOKEN_HEADER = "x-study-token"
TOKEN_COOKIE = "hwire_study_token"
_TOKEN = re.compile(r"[A-Za-z0-9._~-]{1,256}")
_FILE = re.compile(r"[0-9a-f]{16}\.(png|html)")
_MAX_BODY = 64 * 1024
_STATUS = {Outcome.RECORDED: 200, Outcome.DUPLICATE: 409, Outcome.UNKNOWN_PARTICIPANT: 404,
           Outcome.UNKNOWN_PAIR: 404}


class _TokenGate:
    """ASGI middleware: 403 for every request without ``token``. A valid
    ``?token=`` also sets the token cookie, so the page's own requests (its
    pictures, the 3D pages, the API) carry it."""

    def __init__(self, app, token: str):
        self.app, self.token = app, token

    def _found(self, scope) -> tuple[bool, bool]:
        """(whether the request carries the token, whether it came in the query)."""
        query = parse_qs(scope.get("query_string", b"").decode("latin-1"))
        if any(hmac.compare_digest(t.encode(), self.token.encode()) for t in query.get("token", [])):
            return True, True
        for name, value in scope.get("headers", []):
            value = value.decode("latin-1")
            if name == TOKEN_HEADER.encode() and hmac.compare_digest(value.encode(), self.token.encode()):
                return True, False
            if name == b"authorization" and value.startswith("Bearer ") and hmac.compare_digest(
                    value[7:].encode(), self.token.encode()):
                return True, False
            if name == b"cookie":
                cookie = SimpleCookie()
                with contextlib.suppress(Exception):
                    cookie.load(value)
                if TOKEN_COOKIE in cookie and hmac.compare_digest(cookie[TOKEN_COOKIE].value.encode(),
                                                                 self.token.encode()):
                    return True, False
        return False, False

    async def __call__(self, scope, receive, send):
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        ok, in_query = self._found(scope)
        if not ok:
            from starlette.responses import JSONResponse

            return await JSONResponse({"error": "this study needs its token (?token=...)"}, 403)(scope, receive, send)
        if not in_query:
            return await self.app(scope, receive, send)

        async def send_with_cookie(message):
            if message["type"] == "http.response.start":
                cookie = f"{TOKEN_COOKIE}={self.token}; Path=/; HttpOnly; SameSite=Lax"
                message = {**message, "headers": [*message.get("headers", []), (b"set-cookie", cookie.encode())]}
            await send(message)

        return await self.app(scope, receive, send_with_cookie)


def _error(status: int, text: str):
    from starlette.responses import JSONResponse

    return JSONResponse({"error": text}, status)


def create_app(study: str | os.PathLike, token: str | None = None, title: str = "Which house is better?"):
    """The ASGI app of the study folder ``study``.

    Parameters
    ----------
    study : path
        A folder ``hwire study create`` wrote.
    token : str, optional
        Required on every request (403 without it): 1-256 characters of
        ``[A-Za-z0-9._~-]``, safe in a link and a cookie.
    title : str
        The heading of the participant's page.

    Raises
    ------
    ReadError, FormatError
        No study at ``study``.
    UsageError
        A token with other characters.
    """
    from starlette.applications import Starlette
    from starlette.responses import FileResponse, HTMLResponse, JSONResponse
    from starlette.routing import Route

    from housewire_data.format.errors import UsageError

    if token is not None and not _TOKEN.fullmatch(token):
        raise UsageError("--token: expected 1-256 characters of A-Z a-z 0-9 . _ ~ - (it goes into links and a cookie)")
    study = Path(study)
    db = StudyDatabase(study)
    houses = study / HOUSES_DIR
    page = participant_page(title)
    no_store = {"Cache-Control": "no-store"}

    def _pair_json(pid: str) -> dict:
        nxt = db.next_pair(pid)
        if nxt is None:
            return {"finished": True}
        pair, left, right, done, total = nxt
        return {"pair": pair, "left": f"/{HOUSES_DIR}/{db.stem(left)}.png",
                "right": f"/{HOUSES_DIR}/{db.stem(right)}.png", "done": done, "total": total}

    async def index(request):
        return HTMLResponse(page, headers=no_store)

    async def house_file(request):
        name = request.path_params["name"]
        if not _FILE.fullmatch(name) or not (houses / name).is_file():
            return _error(404, f"no house file {name!r}")
        return FileResponse(houses / name)

    async def next_pair(request):
        pid = request.query_params.get("participant")
        if not valid_participant(pid):
            return _error(400, "participant: expected 1-64 characters of A-Z a-z 0-9 _ -")
        db.register(pid)
        return JSONResponse(_pair_json(pid), headers=no_store)

    async def choice(request):
        body = await request.body()
        if len(body) > _MAX_BODY:
            return _error(400, f"body over {_MAX_BODY} bytes")
        try:
            data = json.loads(body)
        except (ValueError, UnicodeDecodeError):
            return _error(400, "body: expected a JSON object")
        if not isinstance(data, dict):
            return _error(400, "body: expected a JSON object")
        pid, pair, side = data.get("participant"), data.get("pair"), data.get("choice")
        if not valid_participant(pid):
            return _error(400, "participant: expected 1-64 characters of A-Z a-z 0-9 _ -")
        if not isinstance(pair, int) or isinstance(pair, bool):
            return _error(400, "pair: expected an integer pair id")
        if side not in ("left", "right"):
            return _error(400, 'choice: expected "left" or "right"')
        if not -(2 ** 63) <= pair < 2 ** 63:
            return _error(404, f"no pair {pair}")
        outcome = db.record_choice(pid, pair, side)
        if outcome != Outcome.RECORDED:
            what = {Outcome.DUPLICATE: f"participant {pid} already chose in pair {pair}",
                    Outcome.UNKNOWN_PARTICIPANT: f"no participant {pid} (GET /api/next registers one)",
                    Outcome.UNKNOWN_PAIR: f"no pair {pair}"}[outcome]
            return _error(_STATUS[outcome], what)
        return JSONResponse({"recorded": True})

    async def busy(request, exc):
        # another process holds the database's write lock for over 30 s: try again, not a server fault
        return _error(503, f"the study database is busy ({exc}); try again")

    @contextlib.asynccontextmanager
    async def lifespan(app):
        try:
            yield
        finally:
            db.close()

    app = Starlette(routes=[
        Route("/", index, methods=["GET"]),
        Route(f"/{HOUSES_DIR}/{{name}}", house_file, methods=["GET"]),
        Route("/api/next", next_pair, methods=["GET"]),
        Route("/api/choice", choice, methods=["POST"]),
    ], lifespan=lifespan, exception_handlers={sqlite3.OperationalError: busy})
    return _TokenGate(app, token) if token else app


def serve_study(study: str | os.PathLike, host: str = "127.0.0.1", port: int = 8000, token: str | None = None,
                log_level: str = "warning", announce=None) -> None:
    """Serve the study folder ``study`` with uvicorn until interrupted.

    The study is opened and the address bound before the server starts, so
    a missing study or a port in use is one :class:`HousewireError`.
    ``announce(url)`` is called with the address to send participants
    (``port=0`` picks a free port).
    """
    import socket

    import uvicorn

    from housewire_data.format.errors import UsageError

    app = create_app(study, token)
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    sock = socket.socket(family, socket.SOCK_STREAM)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind((host, port))
    except OSError as e:
        sock.close()
        raise UsageError(f"{host}:{port}: cannot listen there ({e.strerror or e})") from None
    port = sock.getsockname()[1]
    if announce is not None:
        shown = f"[{host}]" if family == socket.AF_INET6 else host
        announce(f"http://{shown}:{port}/" + (f"?token={token}" if token else ""))
    server = uvicorn.Server(uvicorn.Config(app, log_level=log_level))
    server.run(sockets=[sock])
