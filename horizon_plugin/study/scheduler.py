"""Connecting to a Dask scheduler for ``horizon sweep --scheduler``, safely.

The address is checked before anything connects (``tcp://`` or ``tls://HOST:PORT``; a web
address is refused), a plain-TCP server is probed for the Dask handshake (a scheduler speaks
first), TLS files are passed as distributed's ``Security`` with encryption required, and an
unauthenticated scheduler off this machine gets a warning naming the risk.
"""

from __future__ import annotations

import sys
from pathlib import Path
from typing import Any

from horizon_plugin.core.errors import UserInputError

__all__ = ["dask_client", "is_loopback", "probe_scheduler", "scheduler_address"]


def scheduler_address(address: str) -> tuple[str, str, int]:
    """``tcp://HOST:PORT`` (or ``tls://``, or ``HOST:PORT``) as (scheme, host, port), or one line."""
    from urllib.parse import urlsplit

    raw = address.strip()
    if not raw:
        raise UserInputError("--scheduler '': expected a Dask scheduler address like tcp://127.0.0.1:8786")
    u = urlsplit(raw if "://" in raw else "tcp://" + raw)
    if u.scheme in ("http", "https"):
        raise UserInputError(
            f"--scheduler {address}: an {u.scheme}:// address is a web page (the dashboard?); expected the "
            "scheduler's tcp://HOST:PORT or tls://HOST:PORT"
        )
    try:
        port = u.port
    except ValueError:
        port = None
    if u.scheme not in ("tcp", "tls") or not u.hostname or port is None or u.path not in ("", "/"):
        raise UserInputError(f"--scheduler {address}: expected a Dask scheduler address like tcp://HOST:PORT")
    return u.scheme, u.hostname, port


def is_loopback(host: str) -> bool:
    """Whether ``host`` is this machine (``localhost``, a loopback address, or a name resolving only to
    them)."""
    import ipaddress
    import socket

    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        try:
            return all(ipaddress.ip_address(a[4][0]).is_loopback for a in socket.getaddrinfo(host, None))
        except (OSError, ValueError):
            return False


def probe_scheduler(address: str, host: str, port: int, timeout_s: float = 5.0) -> None:
    """Refuse a server that does not speak the Dask protocol, before distributed reads from it.

    A Dask scheduler speaks first on a new TCP connection (its handshake: an 8-byte frame length);
    a web server, an echo or nothing there gets one line instead of distributed reading garbage.

    Parameters
    ----------
    address
        The address as the user gave it, for the message.
    host, port
        Where to connect.
    timeout_s
        How long to wait for the handshake, s.
    """
    import socket
    import struct

    try:
        sock = socket.create_connection((host, port), timeout=timeout_s)
    except OSError as exc:
        raise UserInputError(f"--scheduler {address}: cannot connect ({exc.strerror or exc})") from None
    try:
        with sock:
            head = b""
            while len(head) < 8:
                chunk = sock.recv(8 - len(head))
                if not chunk:
                    break
                head += chunk
    except TimeoutError:
        raise UserInputError(
            f"--scheduler {address}: the server there sent nothing in {timeout_s:g} s; not a Dask scheduler"
        ) from None
    except OSError as exc:
        raise UserInputError(f"--scheduler {address}: cannot connect ({exc.strerror or exc})") from None
    (n,) = struct.unpack("<Q", head) if len(head) == 8 else (0,)
    if not 0 < n < 64 * 1024 * 1024:
        raise UserInputError(
            f"--scheduler {address}: the server there does not speak the Dask protocol "
            f"(it sent {head[:8]!r}); expected a dask.distributed scheduler"
        )


def dask_client(
    address: str,
    tls_ca_file: str | None = None,
    tls_cert_file: str | None = None,
    tls_key_file: str | None = None,
) -> Any:
    """A dask.distributed Client for ``address``, with the TLS files passed as its Security.

    One line on a bad address or a failed connection, and a warning for an unauthenticated
    remote scheduler.

    Parameters
    ----------
    address
        The scheduler, ``tcp://HOST:PORT`` or ``tls://HOST:PORT``.
    tls_ca_file, tls_cert_file, tls_key_file
        CA certificate, client certificate and client key (TLS); none for a plain connection.

    Returns
    -------
    distributed.Client
        The connected client.
    """
    scheme, host, port = scheduler_address(address)
    tls = (tls_ca_file, tls_cert_file, tls_key_file)
    for flag, f in zip(("--tls-ca-file", "--tls-cert-file", "--tls-key-file"), tls):
        if f is not None and not Path(f).is_file():
            raise UserInputError(f"{flag} {f}: no such file")
    try:
        from dask.distributed import Client
        from distributed.security import Security
    except ImportError:
        raise UserInputError("--scheduler needs dask.distributed (pip install -e '.[dask]')") from None
    security = None
    if any(tls):
        security = Security(
            tls_ca_file=tls_ca_file,
            tls_client_cert=tls_cert_file,
            tls_client_key=tls_key_file,
            require_encryption=True,
        )
        scheme = "tls"
    if not is_loopback(host) and security is None:
        sys.stderr.write(
            f"horizon sweep: warning: the scheduler {host}:{port} is not on this machine and the connection "
            "is neither encrypted nor authenticated: anyone who can reach it can run code on its workers "
            "and read the results (pass --tls-ca-file, --tls-cert-file, --tls-key-file)\n"
        )
    if scheme == "tcp":
        probe_scheduler(address, host, port)
    try:
        return Client(f"{scheme}://{host}:{port}", timeout=10, security=security)
    except Exception as exc:  # OSError, TimeoutError, a server that is not a scheduler (MemoryError, ...)
        why = f"{type(exc).__name__}: {exc}" if str(exc) else type(exc).__name__
        raise UserInputError(f"--scheduler {address}: cannot connect to a Dask scheduler ({why})") from None
